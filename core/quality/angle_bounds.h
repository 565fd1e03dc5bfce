// The angle bound [θmin, θmax] every triangle of an output must meet: what the
// methods aim at and what the quality report measures against.
#pragma once

namespace nonobtuse {

struct AngleBounds {
  double min_angle_deg = 30;  // θmin, degrees, in [0, 60]; default 30
  double max_angle_deg = 90;  // θmax, degrees, in [60, 180]; default 90
};

// Throws std::invalid_argument naming the bound that is out of range. The
// one place the ranges are checked: every caller that takes bounds from a
// user (the dispatcher, the methods, the CLI and the server through them)
// calls this.
void validate(const AngleBounds& bounds);

}  // namespace nonobtuse
