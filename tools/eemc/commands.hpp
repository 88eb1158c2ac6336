#pragma once
// Subcommand table of the eemc CLI. Each subcommand lives in cmd_<name>.cpp and is listed here.
namespace eemc::cli {

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the subcommand name

struct Command {
  const char* name;
  const char* usage;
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

inline constexpr Command kCommands[] = {
    {"info", "info FILE.bvh [--json]            joints, frames, frame time, roles and body scale", runInfo},
    {"features", "features FILE.bvh [-o OUT.csv]    lma-v1 features of every keyframe (1/6 s) as CSV", runFeatures},
    {"sample-walk", "sample-walk -o OUT.bvh [--seconds S]  write the bundled procedural neutral walk", runSampleWalk},
    {"predict", "predict --model M.json --input X.csv  evaluate an XGBoost JSON forest or eemc MLP, one line per row", runPredict},
    {"classify", "classify FILE.bvh [--models DIR] [--json]  clip-final PAD, nearest emotion, live estimate per window", runClassify},
    {"edit", "edit IN.bvh (--emotion NAME | --pad P,A,D) -o OUT.bvh [--intensity X] [--generator ae|direct] [--effort on|off] [--expression on|off] [--tempo on|off] [--json]  restyle a clip", runEdit},
    {"evaluate-edits", "evaluate-edits [--data DIR] [--generator ae|direct] [--effort on|off] [--expression on|off] [--only closed-loop|expression] [-o OUT.md]  closed loop, artifacts and the expression scores over every neutral walk", runEvaluateEdits},
    {"physics", "physics IN.bvh [--emotion NAME | --pad P,A,D] [--seconds S] -o OUT.bvh [--policy MLP.json] [--compare] [--json]  Bullet simulation with the edit in the PD loop", runPhysics},
    {"evaluate-physics", "evaluate-physics [--data DIR] [--seconds S] [-o OUT.md]  every neutral walk simulated, unedited and toward six emotions", runEvaluatePhysics},
    {"learn-expression", "learn-expression [--data DIR] -o OUT.json [--report OUT.md]  learn the expression layer from the labelled walks", runLearnExpression},
    {"render", "render IN.bvh [IN2.bvh ...] -o OUT.png [--frames K] [--labels A,B,...] [--ghost] [--view side|front]  contact sheet of poses", runRender},
};

}  // namespace eemc::cli
