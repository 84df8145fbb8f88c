// The case -> physics parameters (see the header).
#include "src/case_params.hpp"

#include <algorithm>

namespace sph {

Diffusion diffusion_model(const CaseConfig& c) {
  const std::string& m = c.diffusion.model;
  if (m == "none") return Diffusion::None;
  if (m == "molteni") return Diffusion::Molteni;
  if (m == "fourtakas") return Diffusion::Fourtakas;
  if (m == "antuono") return Diffusion::Antuono;
  throw ConfigError(c.file + ": density_diffusion.model: unknown model '" + m + "'");
}

}  // namespace sph

namespace sph::refine {

Params make_params(const CaseConfig& c) {
  const auto& R = c.refinement;
  Params p;
  if (R.criterion == "velocity")
    p.criterion = Criterion::Velocity;
  else if (R.criterion == "zone")
    p.criterion = Criterion::Zone;
  else
    throw ConfigError(c.file + ": refinement.criterion: unknown criterion '" + R.criterion + "'");
  if (R.pattern == "aligned")
    p.pattern = Pattern::Aligned;
  else if (R.pattern == "random_rotation")
    p.pattern = Pattern::RandomRotation;
  else
    throw ConfigError(c.file + ": refinement.pattern: unknown pattern '" + R.pattern + "'");
  p.velocity_threshold = R.velocity_threshold;
  for (const ZoneSpec& z : R.zones) p.zones.push_back(Zone{z.lower, z.upper});
  p.epsilon = R.epsilon;
  p.alpha = R.alpha;
  p.linear_density = R.density == "linear";
  p.seed = R.seed;
  p.max_level = std::min(R.max_level, ids::kMaxLevel);
  p.d_ref0 = c.dx;
  p.merge = R.mode == "dynamic" && R.merge.enabled;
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
