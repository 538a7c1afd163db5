#pragma once
/// The one place where the scene chooses its measure module and run writer.
#include "polyshear/dem/system.h"
#include "polyshear/io/run_writer.h"
#include "polyshear/measure/measure.h"

namespace polyshear::scene {
namespace msr = polyshear::measure;
namespace rw = polyshear::io;

/// A piece of the system's contacts (dem::System::contact_pieces) as the measure module reads it;
/// walls: with the wall index of each contact as its wall_id (-1 for grain pairs).
inline msr::ContactView contact_view(const dem::ContactSet& cs, bool walls) {
  msr::ContactView cv;
  cv.i = cs.i, cv.j = cs.j, cv.fx = cs.fx, cv.fy = cs.fy, cv.fz = cs.fz;
  cv.lx = cs.lx, cv.ly = cs.ly, cv.lz = cs.lz, cv.overlap = cs.overlap;
  if (walls) cv.wall_id = cs.wall;
  return cv;
}
}  // namespace polyshear::scene
