// OpenGL 3.3 core: one shader for coloured triangles, one for the map images, glReadPixels for screenshots.
#define GL_GLEXT_PROTOTYPES 1
#include "gl_renderer.h"

#include <GL/glcorearb.h>
#include <algorithm>

#include "kinhaptics/figures/png_file.h"

#include <vector>

namespace kinhaptics::gui {
namespace {

constexpr const char* kColourVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_col;
uniform mat4 u_mvp;
out vec4 v_col;
void main() { v_col = a_col; gl_Position = u_mvp * vec4(a_pos, 1.0); })";
constexpr const char* kColourFs = R"(#version 330 core
in vec4 v_col;
out vec4 o_col;
void main() { o_col = v_col; })";
constexpr const char* kImageVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec2 a_uv;
uniform mat4 u_mvp;
out vec2 v_uv;
void main() { v_uv = a_uv; gl_Position = u_mvp * vec4(a_pos, 1.0); })";
constexpr const char* kImageFs = R"(#version 330 core
in vec2 v_uv;
uniform sampler2D u_tex;
out vec4 o_col;
void main() { o_col = texture(u_tex, v_uv); })";

unsigned Compile(GLenum type, const char* src, std::string& error) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    error = std::string("shader compile failed: ") + log;
  }
  return s;
}

unsigned Link(const char* vs, const char* fs, std::string& error) {
  const GLuint v = Compile(GL_VERTEX_SHADER, vs, error), f = Compile(GL_FRAGMENT_SHADER, fs, error);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) error = "shader link failed";
  return p;
}

const void* Offset(std::size_t bytes) { return reinterpret_cast<const void*>(bytes); }

}  // namespace

bool GlRenderer::Init() {
  colour_program_ = Link(kColourVs, kColourFs, error_);
  image_program_ = Link(kImageVs, kImageFs, error_);
  if (!error_.empty()) return false;
  colour_mvp_ = glGetUniformLocation(colour_program_, "u_mvp");
  image_mvp_ = glGetUniformLocation(image_program_, "u_mvp");
  image_sampler_ = glGetUniformLocation(image_program_, "u_tex");

  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), Offset(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex), Offset(offsetof(Vertex, rgba)));

  glGenVertexArrays(1, &image_vao_);
  glGenBuffers(1, &image_vbo_);
  glBindVertexArray(image_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, image_vbo_);
  glBufferData(GL_ARRAY_BUFFER, 6 * 5 * sizeof(float), nullptr, GL_DYNAMIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), Offset(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), Offset(3 * sizeof(float)));
  glBindVertexArray(0);

  glGenTextures(2, textures_.data());
  for (unsigned t : textures_) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  return glGetError() == GL_NO_ERROR || (error_ = "OpenGL error during init", false);
}

void GlRenderer::DrawMesh(const Mesh& mesh) {
  if (mesh.vertices().empty()) return;
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices().size_bytes()), mesh.vertices().data(),
               GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(mesh.vertices().size()));
}

void GlRenderer::Draw(const FrameGeometry& frame, int fb_width, int fb_height) {
  glViewport(0, 0, fb_width, fb_height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.09f, 0.09f, 0.10f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  const Viewport& vp = frame.view;
  const GLint vx = static_cast<GLint>(vp.x), vw = static_cast<GLint>(vp.width), vh = static_cast<GLint>(vp.height);
  const GLint vy = fb_height - static_cast<GLint>(vp.y) - vh;  // GL's origin is bottom-left
  glViewport(vx, vy, vw, vh);
  glScissor(vx, vy, vw, vh);
  glEnable(GL_SCISSOR_TEST);
  glClearColor(frame.background.r, frame.background.g, frame.background.b, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  const Eigen::Matrix4f mvp = frame.camera.Projection(vp) * frame.camera.View();
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  glUseProgram(colour_program_);
  glUniformMatrix4fv(colour_mvp_, 1, GL_FALSE, mvp.data());
  DrawMesh(frame.opaque);

  glUseProgram(image_program_);
  glUniformMatrix4fv(image_mvp_, 1, GL_FALSE, mvp.data());
  glUniform1i(image_sampler_, 0);
  glActiveTexture(GL_TEXTURE0);
  glDepthMask(GL_FALSE);
  for (std::size_t i = 0; i < frame.maps.size(); ++i) {
    const PlaneImage& img = frame.maps[i];
    if (!img.visible || img.width <= 0 || img.height <= 0) continue;
    glBindTexture(GL_TEXTURE_2D, textures_[i]);
    if (uploaded_version_[i] != img.version || texture_w_[i] != img.width || texture_h_[i] != img.height) {
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      if (texture_w_[i] != img.width || texture_h_[i] != img.height) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, img.width, img.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
      } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
      }
      uploaded_version_[i] = img.version;
      texture_w_[i] = img.width;
      texture_h_[i] = img.height;
    }
    const float x0 = static_cast<float>(img.lo.x()), y0 = static_cast<float>(img.lo.y());
    const float x1 = static_cast<float>(img.hi.x()), y1 = static_cast<float>(img.hi.y());
    const float z = static_cast<float>(img.z);
    const float quad[6 * 5] = {x0, y0, z, 0, 0, x1, y0, z, 1, 0, x1, y1, z, 1, 1,
                               x0, y0, z, 0, 0, x1, y1, z, 1, 1, x0, y1, z, 0, 1};
    glBindVertexArray(image_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, image_vbo_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof quad, quad);
    glDrawArrays(GL_TRIANGLES, 0, 6);
  }
  glDepthMask(GL_TRUE);

  glUseProgram(colour_program_);
  DrawMesh(frame.overlay);
  glDepthMask(GL_FALSE);
  DrawMesh(frame.transparent);
  glDepthMask(GL_TRUE);

  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, fb_width, fb_height);
}

void GlRenderer::Shutdown() {
  glDeleteTextures(2, textures_.data());
  glDeleteBuffers(1, &vbo_);
  glDeleteBuffers(1, &image_vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteVertexArrays(1, &image_vao_);
  glDeleteProgram(colour_program_);
  glDeleteProgram(image_program_);
}

std::optional<std::string> SaveBackBufferPng(const std::string& path, int width, int height) {
  if (width <= 0 || height <= 0) return path + ": cannot write the PNG: empty framebuffer";
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  std::vector<unsigned char> pixels(row * static_cast<std::size_t>(height)), flipped(pixels.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  for (int y = 0; y < height; ++y) {  // GL rows run bottom-up, PNG rows top-down
    std::copy_n(pixels.data() + row * static_cast<std::size_t>(height - 1 - y), row,
                flipped.data() + row * static_cast<std::size_t>(y));
  }
  return figures::WritePngFile(path, width, height, flipped.data());
}

}  // namespace kinhaptics::gui
