#pragma once
// OpenGL 3.3 core renderer of a FrameGeometry, and the screenshot of the back buffer.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "frame.h"

namespace kinhaptics::gui {

class GlRenderer {
 public:
  /// Compiles the shaders and creates the buffers; needs a current 3.3 core context. False on failure
  /// (with the reason in error()).
  bool Init();
  /// Draws the 3-D view into its viewport of a framebuffer fb_width x fb_height [px] and clears the rest.
  void Draw(const FrameGeometry& frame, int fb_width, int fb_height);
  void Shutdown();
  const std::string& error() const { return error_; }

 private:
  void DrawMesh(const Mesh& mesh);
  unsigned colour_program_ = 0, image_program_ = 0;
  int colour_mvp_ = -1, image_mvp_ = -1, image_sampler_ = -1;
  unsigned vao_ = 0, vbo_ = 0, image_vao_ = 0, image_vbo_ = 0;
  std::array<unsigned, 2> textures_{};
  std::array<std::uint64_t, 2> uploaded_version_{};
  std::array<int, 2> texture_w_{}, texture_h_{};
  std::string error_;
};

/// Reads the back buffer (width x height) and writes it as a PNG, top row first. The reason when writing
/// failed ("PATH: cannot write the PNG: ...").
std::optional<std::string> SaveBackBufferPng(const std::string& path, int width, int height);

}  // namespace kinhaptics::gui
