// Ground the robot walks on: flat, a plane sloped in any heading, or a rough height field.
// The terrain is added to the robot's MJCF as text before compiling, so any robot gets
// any terrain without editing its model file.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cascade::sim {

struct TerrainSpec {
  enum class Kind { kFlat, kSlope, kRough };
  Kind kind = Kind::kFlat;
  double slope_deg = 0;       ///< kSlope: inclination; positive rises along the heading.
  double slope_heading = 0;   ///< kSlope: direction of ascent in the world, rad from +x.
  double amplitude = 0.02;    ///< kRough: peak height deviation (m).
  double wavelength = 0.5;    ///< kRough: typical bump spacing (m).
  uint64_t seed = 1;          ///< kRough: fixes the bumps.
  double half_size = 10;      ///< Terrain extends over [-half_size, half_size]^2 (m).
  double friction = 1.0;      ///< Sliding friction of the ground.
};

/// Parses "flat", "slope:DEG[:HEADING_RAD]" or "rough:AMPLITUDE:WAVELENGTH[:SEED]".
bool ParseTerrain(const std::string& text, TerrainSpec* out, std::string* error);

/// One-line description, e.g. "slope 5 deg heading 0 rad".
std::string DescribeTerrain(const TerrainSpec& t);

/// The name of the terrain's geom in every compiled scene.
inline constexpr const char* kTerrainGeom = "terrain";

/// Inserts the terrain (geom named kTerrainGeom, plus an hfield asset when rough) into an
/// MJCF document that has a <worldbody>. Returns false when the text has no </worldbody>.
bool AddTerrainToXml(const std::string& robot_xml, const TerrainSpec& terrain, std::string* scene,
                     std::string* error);

/// A terrain height function that matches what the compiled model collides with.
class TerrainHeight {
 public:
  explicit TerrainHeight(const TerrainSpec& spec);
  /// Ground height at (x, y) in the world (m).
  double operator()(double x, double y) const;
  /// Unit normal of the ground at (x, y).
  void Normal(double x, double y, double normal[3]) const;
  /// Writes the height field samples into a compiled model (no-op unless rough).
  void FillModel(mjModel* m) const;

  int rows() const { return rows_; }

 private:
  double Sample(int row, int col) const { return samples_[static_cast<size_t>(row) * rows_ + col]; }

  TerrainSpec spec_;
  int rows_ = 0;       // Square grid of rows_ x rows_ samples for kRough.
  double min_ = 0;     // Lowest and highest sample, to normalise into MuJoCo's [0, 1].
  double max_ = 0;
  std::vector<double> samples_;
};

}  // namespace cascade::sim
