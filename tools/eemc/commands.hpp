#pragma once
// Subcommand table of the eemc CLI. Each subcommand lives in cmd_<name>.cpp and is listed here.
namespace eemc::cli {

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the subcommand name

struct Command {
  const char* name;
  const char* arguments;  // every argument and option the command takes
  const char* summary;
  bool readsBvh;          // also takes --units and --max-bvh-mb
  CommandFn run;
};

int runInfo(int argc, char** argv);
int runFeatures(int argc, char** argv);
int runSampleWalk(int argc, char** argv);
int runClassify(int argc, char** argv);
int runEdit(int argc, char** argv);
int runEvaluateEdits(int argc, char** argv);
int runPredict(int argc, char** argv);
int runPhysics(int argc, char** argv);
int runEvaluatePhysics(int argc, char** argv);
int runRender(int argc, char** argv);
int runLearnExpression(int argc, char** argv);

// `eemc --help` lists these; `eemc <command> --help` prints one. The README's command list matches this
// table (a test checks the names).
inline constexpr Command kCommands[] = {
    {"info", "FILE.bvh [--json]", "joints, frames, frame time, units, humanoid roles and body scale", true, runInfo},
    {"features", "FILE.bvh [-o|--output OUT.csv]", "the lma-v1 features of every 1/6 s keyframe, as CSV", true, runFeatures},
    {"sample-walk", "-o OUT.bvh [--seconds S]", "write the bundled procedural neutral walk", false, runSampleWalk},
    {"predict", "--model M.json --input X.csv", "evaluate an XGBoost JSON forest or an eemc MLP, one line per CSV row", false, runPredict},
    {"classify", "FILE.bvh [--models DIR] [--json]", "clip-final PAD, nearest emotion, live estimate per keyframe", true, runClassify},
    {"edit",
     "IN.bvh (--emotion NAME | --pad P,A,D) -o OUT.bvh [--intensity X] [--generator ae|direct] [--effort on|off] "
     "[--expression on|off] [--kernel-width W] [--tempo on|off] [--models DIR] [--json]",
     "restyle a clip toward an emotion", true, runEdit},
    {"evaluate-edits",
     "[--data DIR] [--models DIR] [--generator ae|direct] [--effort on|off] [--expression on|off] [--only closed-loop|expression] "
     "[--rules-with-expression X] [--expression-target preset|label] [--kernel-width W] [--tempo on|off] [-o OUT.md]",
     "closed loop, artifacts and expression scores over every neutral walk", true, runEvaluateEdits},
    {"physics",
     "IN.bvh [--emotion NAME | --pad P,A,D] -o OUT.bvh [--seconds S] [--models DIR] [--policy MLP.json] [--solver-iterations N] "
     "[--gain-scale X] [--no-residual] [--compare] [--json]",
     "Bullet simulation with the edit in the PD loop", true, runPhysics},
    {"evaluate-physics", "[--data DIR] [--models DIR] [--seconds S] [--limit N] [-o OUT.md]",
     "every neutral walk simulated, unedited and toward six emotions", true, runEvaluatePhysics},
    {"learn-expression", "[--data DIR] -o OUT.json [--report OUT.md]", "learn the expression layer from the labelled walks", true,
     runLearnExpression},
    {"render",
     "IN.bvh [IN2.bvh ...] -o OUT.png [--frames K] [--labels A,B,...] [--ghost] [--view side|front] [--cell WxH] [--title TEXT]",
     "contact sheet of evenly spaced poses per clip", true, runRender},
};

}  // namespace eemc::cli
