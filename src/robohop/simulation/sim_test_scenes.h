// Hand-built scenes shared by the simulator's tests.
#pragma once

#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation::testing {

inline SimObject Box(const char* category, double cx, double cy, double hx, double hy, double bottom,
                     double top) {
  SimObject o;
  o.category = category;
  o.center = {cx, cy};
  o.half_extent = {hx, hy};
  o.bottom = bottom;
  o.top = top;
  return o;
}

inline SimObject Cylinder(const char* category, double cx, double cy, double r, double top) {
  SimObject o = Box(category, cx, cy, r, r, 0, top);
  o.cylinder = true;
  return o;
}

// One closed room [x0, x0+w] x [y0, y0+h] with the given objects.
inline World OneRoom(double x0, double y0, double w, double h, std::vector<SimObject> objects) {
  World::Layout layout;
  layout.rooms = {cv::Rect2d(x0, y0, w, h)};
  layout.objects = std::move(objects);
  return World::FromLayout(layout);
}

}  // namespace robohop::simulation::testing
