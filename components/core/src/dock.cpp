#include "berth/core/dock.hpp"

#include <numbers>

namespace berth {

std::array<Wall, 3> DockSpec::walls() const {
  const Vec2 c = pose.position();
  const Vec2 dir = direction();
  const Vec2 left{-dir.y(), dir.x()};
  const Vec2 l = c + half_width * left;
  const Vec2 r = c - half_width * left;
  const Vec2 b = c + back_offset * dir;
  return {Wall{l.x(), l.y(), pose.psi, side_length, thickness}, Wall{r.x(), r.y(), pose.psi, side_length, thickness},
          Wall{b.x(), b.y(), pose.psi + std::numbers::pi / 2, 2.0 * half_width + thickness, thickness}};
}

}  // namespace berth
