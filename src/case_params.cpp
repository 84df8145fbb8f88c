// The case -> physics parameters (see the header).
#include "src/case_params.hpp"

#include <algorithm>

namespace sph::refine {

Params make_params(const CaseConfig& c) {
  const auto& R = c.refinement;
  Params p;
  p.criterion = R.criterion == RefinementCriterion::Zone ? Criterion::Zone : Criterion::Velocity;
  p.pattern = R.pattern == SplitPattern::RandomRotation ? Pattern::RandomRotation : Pattern::Aligned;
  p.velocity_threshold = R.velocity_threshold;
  for (const ZoneSpec& z : R.zones) p.zones.push_back(Zone{z.lower, z.upper});
  p.epsilon = R.epsilon;
  p.alpha = R.alpha;
  p.linear_density = R.density == DaughterDensity::Linear;
  p.seed = R.seed;
  p.max_level = std::min(R.max_level, ids::kMaxLevel);
  p.d_ref0 = c.dx;
  p.merge = R.mode == RefinementMode::Dynamic && R.merge.enabled;
  p.merge_velocity_threshold = R.merge.velocity_threshold;
  p.merge_min_steps = static_cast<std::uint64_t>(R.merge.min_steps);
  p.merge_every = static_cast<std::uint64_t>(R.merge.every);
  for (const BlockSpec& b : c.blocks) {
    double h = c.h_over_dx * b.dx;  // as src/scene.cpp: h_over_dx dx, halved per static split
    for (int s = 0; s <= b.split; ++s, h *= 0.5) {
      double hl = h;
      for (int k = 0; k <= p.max_level; ++k, hl = p.alpha * hl) {
        p.h_levels.push_back(hl);
        p.h_level_k.push_back(k);
      }
    }
  }
  return p;
}

}  // namespace sph::refine
