#include "quality/angle_bounds.h"

#include <stdexcept>

namespace nonobtuse {

void validate(const AngleBounds& b) {
  // Negated comparisons so that NaN fails them too.
  if (!(b.min_angle_deg >= 0 && b.min_angle_deg <= 60))
    throw std::invalid_argument("min angle must be in [0, 60] degrees");
  if (!(b.max_angle_deg >= 60 && b.max_angle_deg <= 180))
    throw std::invalid_argument("max angle must be in [60, 180] degrees");
}

}  // namespace nonobtuse
