#include "app/display_panel.h"

#include "app/ui_hint.h"

#include <imgui.h>

namespace morphotex::app {

bool DisplayPanel::build(DisplaySettings& display) {
  if (!ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) return false;
  ImGui::Checkbox("wireframe", &display.draw.wireframe);
  hint("The triangle edges over the surface");
  const bool original_toggled = ImGui::Checkbox("original shape", &display.show_original);
  hint("Show the mesh as loaded, textured by the current cameras");
  const bool photos_toggled = ImGui::Checkbox("every photo on the model", &display.every_photo);
  hint("With several photos: each face wears the photo that sees it best.\n"
       "Off: only the photo in front (its tab), on every face it textures");
  ImGui::Checkbox("photo regions", &display.draw.photo_regions);
  hint("Each face tinted with the colour of the photo it wears (photo 0 orange, 1 blue, 2 green, 3 purple, ...):\n"
       "which photo textures what, and the seams the labelling chose between them");
  const bool fill_toggled = ImGui::Checkbox("fill what no photo sees", &display.draw.fill);
  hint("Faces no photo textures take the colours around them (a smooth diffusion from the textured faces).\n"
       "Off: they stay grey, which shows what the photos do not reach");
  ImGui::Checkbox("feature markers", &display.show_markers);
  hint("Numbered markers on the mesh (faint when behind the surface); drag one to move it");
  ImGui::Checkbox("texture ends at the outline", &display.draw.fragment_outline);
  hint("The photo stops where its subject does (its alpha), per pixel, and the mesh beyond it is grey.\n"
       "Off: whole faces take the photo, the background past the outline filled with the subject's colours\n"
       "(as the exported OBJ and glTF are textured).");
  const bool edges_toggled = ImGui::Checkbox("texture ends where unseen", &display.draw.fragment_edges);
  hint("Per pixel, not per face: the photo reaches as far as it sees the surface (not hidden, not beyond the\n"
       "grazing angle), into the faces beside its own, so the edge is a smooth curve on a coarse mesh.\n"
       "Off: whole faces, as the solver's visibility decides them (and as the exported OBJ and glTF are textured).");
  ImGui::Checkbox("texture stretch heat map", &display.draw.stretch);
  hint("How large each face is on the photo against the global camera's scale:\n"
       "blue squeezed (1/2), white even, red stretched (x2); the legend is in the view's corner");
  ImGui::Checkbox("outline on the photo", &display.show_outline);
  hint("On the photo panel: the outline of the pixels the textured faces use");
  ImGui::Checkbox("view from the global camera", &display.global_view);
  hint("See the model as the photo does (G)");
  ImGui::SliderFloat("onion skin", &display.onion_opacity, 0.0f, 1.0f, "%.2f");
  hint("The photo over the view from the global camera, this opaque");
  ImGui::Checkbox("global camera frustum", &display.show_frustum);
  hint("The global camera's viewing box, in the orbit view");
  ImGui::Checkbox("mirror plane", &display.show_symmetry);
  hint("With a mirrored photo: the plane its pairs are mirrored through, clipped to the mesh's box, and the line\n"
       "where it cuts the mesh (as loaded; drawn on the shape shown). Controls > Mirror plane changes it.");
  ImGui::SliderInt("screenshot scale", &display.screenshot_scale, 1, 4);
  hint("F12 saves the 3D view at this multiple of its size on screen");
  ImGui::Checkbox("transparent screenshots", &display.screenshot_transparent);
  hint("F12 leaves the background transparent (straight alpha: clean edges on any page)");
  return original_toggled || photos_toggled || fill_toggled || edges_toggled;
}

} // namespace morphotex::app
