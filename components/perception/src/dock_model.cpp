#include "berth/perception/dock_model.hpp"

#include "template_residual.hpp"

#include <cmath>

namespace berth::perception {

const char* wallRoleName(WallRole role) {
  switch (role) {
    case WallRole::Left: return "left";
    case WallRole::Right: return "right";
    case WallRole::Back: return "back";
  }
  return "?";
}

std::array<Segment, 3> DockTemplate::localWalls() const {
  const double hl = 0.5 * side_length, hb = half_width + 0.5 * wall_thickness;
  return {Segment{{-hl, half_width}, {hl, half_width}}, Segment{{-hl, -half_width}, {hl, -half_width}},
          Segment{{back_offset, -hb}, {back_offset, hb}}};
}

std::array<Segment, 3> DockTemplate::walls(const Pose2& dock) const {
  auto w = localWalls();
  for (auto& s : w) s = {dock.toParent(s.a), dock.toParent(s.b)};
  return w;
}

Vec2 DockTemplate::entryPoint(const Pose2& dock) const { return dock.toParent({-entry_distance, 0.0}); }

double DockTemplate::radius() const {
  const double hl = 0.5 * side_length;
  const double x = std::max(hl, std::abs(back_offset)), y = half_width + wall_thickness;
  return std::hypot(x, y);
}

DockTemplate resized(const DockTemplate& tpl, double hw, double len) {
  if (hw == tpl.half_width && len == tpl.side_length) return tpl;
  DockTemplate out = tpl;
  out.half_width = hw;
  out.side_length = len;
  out.back_offset = tpl.side_length > 0.0 ? tpl.back_offset * len / tpl.side_length : 0.5 * len;
  out.entry_distance = tpl.entry_distance - 0.5 * tpl.side_length + 0.5 * len;  // same stand-off from the open face
  return out;
}

double templateResidual(const DockTemplate& tpl, const Vec2& point, const Vec2& sensor, WallRole* wall) {
  int k = 0;
  const double r = detail::templateFaceResidual(tpl, detail::sensorSides(tpl, sensor), point.x(), point.y(), &k);
  if (wall) *wall = static_cast<WallRole>(k);
  return r;
}

}  // namespace berth::perception
