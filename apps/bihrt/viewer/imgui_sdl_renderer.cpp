#include "imgui_sdl_renderer.hpp"

#include <cstdint>

namespace bihrt::cli {

ImGuiSdlRenderer::ImGuiSdlRenderer(SDL_Renderer* renderer) : renderer_(renderer) {
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int width = 0, height = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &width, &height);
  // SDL_PIXELFORMAT_RGBA32 is bytes R, G, B, A in memory on any machine, as the atlas is.
  font_ =
      SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STATIC, width, height);
  if (font_ != nullptr) {
    SDL_UpdateTexture(font_, nullptr, pixels, 4 * width);
    SDL_SetTextureBlendMode(font_, SDL_BLENDMODE_BLEND);
    // The atlas is sampled texel for texel; linear filtering would blur the glyphs' edges.
    SDL_SetTextureScaleMode(font_, SDL_ScaleModeNearest);
  }
  io.Fonts->SetTexID(static_cast<ImTextureID>(font_));
}

ImGuiSdlRenderer::~ImGuiSdlRenderer() {
  ImGui::GetIO().Fonts->SetTexID(nullptr);
  if (font_ != nullptr) SDL_DestroyTexture(font_);
}

void ImGuiSdlRenderer::render(const ImDrawData& data) {
  SDL_Rect old_clip;
  const bool clipped = SDL_RenderIsClipEnabled(renderer_) == SDL_TRUE;
  SDL_RenderGetClipRect(renderer_, &old_clip);
  const ImVec2 origin = data.DisplayPos;
  constexpr int kStride = sizeof(ImDrawVert);
  for (int n = 0; n < data.CmdListsCount; ++n) {
    const ImDrawList& list = *data.CmdLists[n];
    for (const ImDrawCmd& command : list.CmdBuffer) {
      if (command.UserCallback != nullptr) {
        if (command.UserCallback != ImDrawCallback_ResetRenderState)
          command.UserCallback(&list, &command);
        continue;
      }
      const ImVec2 low{command.ClipRect.x - origin.x, command.ClipRect.y - origin.y};
      const ImVec2 high{command.ClipRect.z - origin.x, command.ClipRect.w - origin.y};
      if (high.x <= low.x || high.y <= low.y) continue;
      const SDL_Rect clip{static_cast<int>(low.x), static_cast<int>(low.y),
                          static_cast<int>(high.x - low.x), static_cast<int>(high.y - low.y)};
      SDL_RenderSetClipRect(renderer_, &clip);
      const ImDrawVert* first = list.VtxBuffer.Data + command.VtxOffset;
      // ImGui packs a vertex colour as bytes R, G, B, A: SDL_Color's layout.
      SDL_RenderGeometryRaw(renderer_, static_cast<SDL_Texture*>(command.TextureId), &first->pos.x,
                            kStride, reinterpret_cast<const SDL_Color*>(&first->col), kStride,
                            &first->uv.x, kStride,
                            list.VtxBuffer.Size - static_cast<int>(command.VtxOffset),
                            list.IdxBuffer.Data + command.IdxOffset,
                            static_cast<int>(command.ElemCount), sizeof(ImDrawIdx));
    }
  }
  SDL_RenderSetClipRect(renderer_, clipped ? &old_clip : nullptr);
}

}  // namespace bihrt::cli
