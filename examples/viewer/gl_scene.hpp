#pragma once
// The 3D part of the viewer: an orbit camera, a lit ground with a procedural grid, and capsule
// characters (a cylinder per bone, a sphere per joint, a head sphere) drawn with OpenGL 3.3 core.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/contact_sheet.hpp"

namespace viewer {

struct OrbitCamera {
  glm::dvec3 target{0.0, 0.9, 0.0};
  glm::dvec3 panOffset{0.0};
  double yaw = 0.9, pitch = 0.22, distance = 4.6;  // radians, metres
  double fovY = 0.75;

  glm::dvec3 focus() const { return target + panOffset; }
  glm::dvec3 eye() const {
    const glm::dvec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
    return focus() + distance * dir;
  }
  glm::mat4 view() const { return glm::mat4(glm::lookAt(eye(), focus(), glm::dvec3(0, 1, 0))); }
  glm::mat4 projection(double aspect) const { return glm::mat4(glm::perspective(fovY, aspect, 0.05, 200.0)); }
  void orbit(double dx, double dy) {
    yaw -= 0.008 * dx;
    pitch = std::clamp(pitch + 0.008 * dy, -0.2, 1.45);
  }
  void pan(double dx, double dy) {
    const glm::dvec3 f = glm::normalize(focus() - eye());
    const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0)));
    const glm::dvec3 u = glm::cross(r, f);
    panOffset += (-dx * r + dy * u) * (0.0015 * distance);
  }
  void zoom(double wheel) { distance = std::clamp(distance * std::pow(0.9, wheel), 0.8, 40.0); }
};

struct Mesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
};

// Owns its GL program and meshes; destroy it while the context that created them is still current.
class Scene {
 public:
  Scene() = default;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  ~Scene() {
    for (Mesh* m : {&cylinder_, &sphere_, &quad_}) {
      if (m->ebo) glDeleteBuffers(1, &m->ebo);
      if (m->vbo) glDeleteBuffers(1, &m->vbo);
      if (m->vao) glDeleteVertexArrays(1, &m->vao);
    }
    if (program_) glDeleteProgram(program_);
  }

  bool init(std::string& error) {
    const char* vs = R"(#version 330 core
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
uniform mat4 uModel, uViewProj;
out vec3 vNormal, vWorld;
void main() {
  vec4 w = uModel * vec4(aPos, 1.0);
  vWorld = w.xyz;
  vNormal = transpose(inverse(mat3(uModel))) * aNormal;
  gl_Position = uViewProj * w;
})";
    const char* fs = R"(#version 330 core
in vec3 vNormal, vWorld;
uniform vec3 uColour, uEye;
uniform int uGround;
out vec4 fragColour;
void main() {
  vec3 n = normalize(vNormal);
  vec3 light = normalize(vec3(0.4, 1.0, 0.55));
  if (uGround == 1) {
    vec2 g = abs(fract(vWorld.xz - 0.5) - 0.5) / fwidth(vWorld.xz);
    float line = 1.0 - min(min(g.x, g.y), 1.0);
    vec2 g5 = abs(fract(vWorld.xz / 5.0 - 0.5) - 0.5) / fwidth(vWorld.xz / 5.0);
    float major = 1.0 - min(min(g5.x, g5.y), 1.0);
    vec3 c = mix(vec3(0.60, 0.62, 0.60), vec3(0.38, 0.40, 0.40), max(line * 0.7, major));
    float fog = clamp(length(vWorld - uEye) / 45.0, 0.0, 1.0);
    fragColour = vec4(mix(c, vec3(0.74, 0.78, 0.83), fog), 1.0);
    return;
  }
  float diffuse = max(dot(n, light), 0.0);
  float hemi = 0.5 + 0.5 * n.y;
  vec3 v = normalize(uEye - vWorld);
  float spec = pow(max(dot(reflect(-light, n), v), 0.0), 24.0);
  vec3 c = uColour * (0.30 + 0.25 * hemi + 0.65 * diffuse) + vec3(0.18) * spec;
  fragColour = vec4(c, 1.0);
})";
    program_ = link(vs, fs, error);
    if (!program_) return false;
    uModel_ = glGetUniformLocation(program_, "uModel");
    uViewProj_ = glGetUniformLocation(program_, "uViewProj");
    uColour_ = glGetUniformLocation(program_, "uColour");
    uEye_ = glGetUniformLocation(program_, "uEye");
    uGround_ = glGetUniformLocation(program_, "uGround");
    buildMeshes();
    return true;
  }

  void begin(const OrbitCamera& cam, int x, int y, int w, int h) {
    glViewport(x, y, w, h);
    glEnable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);  // open tubes and both sides of the ground are seen
    glUseProgram(program_);
    viewProj_ = cam.projection(static_cast<double>(w) / std::max(1, h)) * cam.view();
    glUniformMatrix4fv(uViewProj_, 1, GL_FALSE, glm::value_ptr(viewProj_));
    const glm::vec3 eye(cam.eye());
    glUniform3fv(uEye_, 1, glm::value_ptr(eye));
  }

  void drawGround(const glm::dvec3& centre) {
    glUniform1i(uGround_, 1);
    const glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(std::round(centre.x), 0.0f, std::round(centre.z))) *
                        glm::scale(glm::mat4(1.0f), glm::vec3(60.0f, 1.0f, 60.0f));
    draw(quad_, m, glm::vec3(1.0f));
    glUniform1i(uGround_, 0);
  }

  // One capsule character: `fr` in canonical metres, shifted by `offset`, feet on y = 0 via `groundY`.
  void drawCharacter(const eemc::render::FigureRig& rig, const eemc::Skeleton& s, const eemc::render::FigureFrame& fr, const glm::dvec3& offset,
                     double groundY, const glm::vec3& colour) {
    glUniform1i(uGround_, 0);
    const glm::dvec3 lift = offset - glm::dvec3(0.0, groundY, 0.0);
    auto shade = [&](int side) { return side < 0 ? colour * 0.78f : colour; };
    for (const auto& bone : rig.bones) {
      const glm::dvec3 a = fr.joints[bone.from] + lift;
      const glm::dvec3 b = (bone.to >= 0 ? fr.joints[bone.to] : fr.endSites[bone.from]) + lift;
      drawCylinder(a, b, bone.radius, shade(bone.side));
      drawSphere(b, bone.radius, shade(bone.side));
      drawSphere(a, bone.radius, shade(bone.side));
    }
    drawSphere(eemc::render::headCentre(rig, fr, s) + lift, rig.headRadius, colour);
  }

  glm::dvec3 project(const glm::dvec3& p, int vpW, int vpH) const {
    const glm::vec4 c = viewProj_ * glm::vec4(glm::vec3(p), 1.0f);
    if (c.w <= 0.0f) return {-1.0, -1.0, -1.0};
    return {(c.x / c.w * 0.5 + 0.5) * vpW, (0.5 - c.y / c.w * 0.5) * vpH, c.z / c.w};
  }

 private:
  static GLuint compile(GLenum type, const char* src, std::string& error) {
    const GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetShaderInfoLog(s, sizeof log, nullptr, log);
      error = std::string("shader compilation failed: ") + log;
      glDeleteShader(s);
      return 0;
    }
    return s;
  }
  static GLuint link(const char* vs, const char* fs, std::string& error) {
    const GLuint v = compile(GL_VERTEX_SHADER, vs, error);
    if (!v) return 0;
    const GLuint f = compile(GL_FRAGMENT_SHADER, fs, error);
    if (!f) {
      glDeleteShader(v);
      return 0;
    }
    const GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetProgramInfoLog(p, sizeof log, nullptr, log);
      error = std::string("shader link failed: ") + log;
      glDeleteProgram(p);
      return 0;
    }
    return p;
  }
  static Mesh upload(const std::vector<float>& vertices, const std::vector<unsigned>& indices) {
    Mesh m;
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)), vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &m.ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)), indices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glBindVertexArray(0);
    m.count = static_cast<GLsizei>(indices.size());
    return m;
  }
  void buildMeshes() {
    constexpr int kSeg = 20, kRings = 12;
    constexpr double kTau = 6.283185307179586;
    std::vector<float> v;
    std::vector<unsigned> i;
    for (int k = 0; k <= kSeg; ++k) {  // unit cylinder, radius 1, y in [0, 1], open ends
      const double a = kTau * k / kSeg;
      for (int e = 0; e < 2; ++e) v.insert(v.end(), {float(std::cos(a)), float(e), float(std::sin(a)), float(std::cos(a)), 0.0f, float(std::sin(a))});
    }
    for (int k = 0; k < kSeg; ++k) {
      const unsigned b = 2 * k;
      i.insert(i.end(), {b, b + 1, b + 2, b + 1, b + 3, b + 2});
    }
    cylinder_ = upload(v, i);
    v.clear();
    i.clear();
    for (int r = 0; r <= kRings; ++r) {  // unit sphere
      const double phi = kTau * 0.5 * r / kRings;
      for (int k = 0; k <= kSeg; ++k) {
        const double a = kTau * k / kSeg;
        const float x = float(std::sin(phi) * std::cos(a)), y = float(std::cos(phi)), z = float(std::sin(phi) * std::sin(a));
        v.insert(v.end(), {x, y, z, x, y, z});
      }
    }
    for (int r = 0; r < kRings; ++r)
      for (int k = 0; k < kSeg; ++k) {
        const unsigned a = r * (kSeg + 1) + k, b = a + kSeg + 1;
        i.insert(i.end(), {a, a + 1, b, a + 1, b + 1, b});
      }
    sphere_ = upload(v, i);
    quad_ = upload({-1, 0, -1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0}, {0, 2, 1, 0, 3, 2});
  }
  void draw(const Mesh& m, const glm::mat4& model, const glm::vec3& colour) {
    glUniformMatrix4fv(uModel_, 1, GL_FALSE, glm::value_ptr(model));
    glUniform3fv(uColour_, 1, glm::value_ptr(colour));
    glBindVertexArray(m.vao);
    glDrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
  }
  void drawSphere(const glm::dvec3& c, double r, const glm::vec3& colour) {
    draw(sphere_, glm::translate(glm::mat4(1.0f), glm::vec3(c)) * glm::scale(glm::mat4(1.0f), glm::vec3(float(r))), colour);
  }
  void drawCylinder(const glm::dvec3& a, const glm::dvec3& b, double r, const glm::vec3& colour) {
    const glm::dvec3 d = b - a;
    const double len = glm::length(d);
    if (len < 1e-6) return;
    const glm::dvec3 y = d / len;
    const glm::dvec3 helper = std::abs(y.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 x = glm::normalize(glm::cross(helper, y));
    const glm::dvec3 z = glm::cross(x, y);
    glm::mat4 m(1.0f);
    m[0] = glm::vec4(glm::vec3(x * r), 0.0f);
    m[1] = glm::vec4(glm::vec3(d), 0.0f);
    m[2] = glm::vec4(glm::vec3(z * r), 0.0f);
    m[3] = glm::vec4(glm::vec3(a), 1.0f);
    draw(cylinder_, m, colour);  // open tube: the caps are the joint spheres
  }

  GLuint program_ = 0;
  GLint uModel_ = -1, uViewProj_ = -1, uColour_ = -1, uEye_ = -1, uGround_ = -1;
  Mesh cylinder_, sphere_, quad_;
  glm::mat4 viewProj_{1.0f};
};

}  // namespace viewer
