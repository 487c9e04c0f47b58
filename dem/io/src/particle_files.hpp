#pragma once
// The discs of a scene's particle file (data/scenes/README.md, "Particles"), appended to `p`.
// CSV: a header line naming x_m, y_m, radius_m and optionally vx_m_per_s, vy_m_per_s, fixed;
// '#' comment lines; one disc per row. HDF5: datasets x_m, y_m (or position_m, N x 2), radius_m,
// optionally vx_m_per_s, vy_m_per_s (or velocity_m_per_s), fixed, in `group` ("/" for the root).
// Radii are > 0, fixed is 0 or 1, every number finite. Throws SceneFileError: the particle file
// with its line for a bad row or column, else `scene_file` and its key `scene_key`.
#include <filesystem>
#include <string>

#include "demla/dem/scene.hpp"

namespace demla::dem {

void load_particles_csv(const std::filesystem::path& file, ParticleInit& p, const std::string& scene_file,
                        const std::string& scene_key);
void load_particles_h5(const std::filesystem::path& file, const std::string& group, ParticleInit& p,
                       const std::string& scene_file, const std::string& scene_key);

}  // namespace demla::dem
