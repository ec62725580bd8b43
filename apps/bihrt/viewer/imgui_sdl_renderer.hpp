// Draws Dear ImGui's frames with SDL's 2D renderer (SDL_RenderGeometryRaw, SDL 2.0.18), which
// works with every SDL video driver, Xvfb's included, OpenGL or not. Debian's libimgui-dev
// compiles ImGui's SDL platform backend (input, window) into libimgui.a but not its
// SDL-renderer backend, so this is that backend's drawing half.
#pragma once

#include <SDL.h>
#include <imgui.h>

namespace bihrt::cli {

class ImGuiSdlRenderer {
 public:
  /// Uploads ImGui's font atlas into a texture of `renderer`, which must outlive this.
  explicit ImGuiSdlRenderer(SDL_Renderer* renderer);
  ~ImGuiSdlRenderer();
  ImGuiSdlRenderer(const ImGuiSdlRenderer&) = delete;
  ImGuiSdlRenderer& operator=(const ImGuiSdlRenderer&) = delete;

  /// Draws ImGui::GetDrawData() of the frame just ended by ImGui::Render().
  void render(const ImDrawData& data);

 private:
  SDL_Renderer* renderer_;
  SDL_Texture* font_ = nullptr;
};

}  // namespace bihrt::cli
