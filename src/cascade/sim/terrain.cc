#include "cascade/sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "cascade/math/angle.h"

namespace cascade::sim {
namespace {

using math::kPi;
constexpr double kGridStep = 0.04;  // Height field resolution (m): finer than any foot.

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) parts.push_back(part);
  return parts;
}

bool ToDouble(const std::string& s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(*out);
}

}  // namespace

bool ParseTerrain(const std::string& text, TerrainSpec* out, std::string* error) {
  const std::vector<std::string> p = Split(text, ':');
  TerrainSpec t;
  const std::string usage = "terrain '" + text +
                            "': expected flat, slope:DEG[:HEADING_RAD] or rough:AMPLITUDE:WAVELENGTH[:SEED]";
  if (p.empty()) {
    *error = usage;
    return false;
  }
  if (p[0] == "flat" && p.size() == 1) {
    t.kind = TerrainSpec::Kind::kFlat;
  } else if (p[0] == "slope" && (p.size() == 2 || p.size() == 3)) {
    t.kind = TerrainSpec::Kind::kSlope;
    if (!ToDouble(p[1], &t.slope_deg) || (p.size() == 3 && !ToDouble(p[2], &t.slope_heading))) {
      *error = usage;
      return false;
    }
    if (std::abs(t.slope_deg) >= 45) {
      *error = "terrain '" + text + "': slope must be within (-45, 45) degrees";
      return false;
    }
  } else if (p[0] == "rough" && (p.size() == 3 || p.size() == 4)) {
    t.kind = TerrainSpec::Kind::kRough;
    double seed = 1;
    if (!ToDouble(p[1], &t.amplitude) || !ToDouble(p[2], &t.wavelength) ||
        (p.size() == 4 && (!ToDouble(p[3], &seed) || seed < 0))) {
      *error = usage;
      return false;
    }
    t.seed = static_cast<uint64_t>(seed);
    if (!(t.amplitude >= 0 && t.amplitude <= 0.5) || !(t.wavelength >= 0.1 && t.wavelength <= 20)) {
      *error = "terrain '" + text + "': amplitude must be in [0, 0.5] m and wavelength in [0.1, 20] m";
      return false;
    }
  } else {
    *error = usage;
    return false;
  }
  *out = t;
  return true;
}

std::string DescribeTerrain(const TerrainSpec& t) {
  std::ostringstream s;
  switch (t.kind) {
    case TerrainSpec::Kind::kFlat: s << "flat"; break;
    case TerrainSpec::Kind::kSlope: s << "slope " << t.slope_deg << " deg heading " << t.slope_heading << " rad"; break;
    case TerrainSpec::Kind::kRough:
      s << "rough amplitude " << t.amplitude << " m wavelength " << t.wavelength << " m seed " << t.seed;
      break;
  }
  return s.str();
}

bool AddTerrainToXml(const std::string& robot_xml, const TerrainSpec& t, std::string* scene,
                     std::string* error) {
  const size_t world_end = robot_xml.rfind("</worldbody>");
  const size_t doc_end = robot_xml.rfind("</mujoco>");
  if (world_end == std::string::npos || doc_end == std::string::npos || doc_end < world_end) {
    *error = "model has no <worldbody> ... </worldbody> inside <mujoco>";
    return false;
  }
  std::ostringstream geom;
  geom.precision(12);
  const std::string common = " contype=\"1\" conaffinity=\"0\" condim=\"3\" group=\"0\" friction=\"" +
                             std::to_string(t.friction) + " 0.005 0.0001\" material=\"cascade_ground\"";
  std::ostringstream assets;
  assets.precision(12);
  assets << "<asset>\n"
         << "  <texture name=\"cascade_sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\".55 .7 .85\" "
            "rgb2=\".12 .15 .2\" width=\"64\" height=\"512\"/>\n"
         << "  <texture name=\"cascade_grid\" type=\"2d\" builtin=\"checker\" rgb1=\".32 .36 .42\" "
            "rgb2=\".42 .46 .52\" width=\"512\" height=\"512\" mark=\"edge\" markrgb=\".7 .7 .7\"/>\n"
         << "  <material name=\"cascade_ground\" texture=\"cascade_grid\" texrepeat=\"1 1\" "
            "texuniform=\"true\" reflectance=\"0.05\"/>\n";
  switch (t.kind) {
    case TerrainSpec::Kind::kFlat:
      geom << "<geom name=\"terrain\" type=\"plane\" size=\"" << t.half_size << " " << t.half_size << " 0.1\""
           << common << "/>\n";
      break;
    case TerrainSpec::Kind::kSlope: {
      // Rotate the plane's normal away from +z by the slope about the axis that is
      // horizontal and perpendicular to the ascent heading.
      const double angle = t.slope_deg * kPi / 180;
      const double ax = std::sin(t.slope_heading), ay = -std::cos(t.slope_heading);
      geom << "<geom name=\"terrain\" type=\"plane\" size=\"" << t.half_size << " " << t.half_size
           << " 0.1\" quat=\"" << std::cos(angle / 2) << " " << std::sin(angle / 2) * ax << " "
           << std::sin(angle / 2) * ay << " 0\"" << common << "/>\n";
      break;
    }
    case TerrainSpec::Kind::kRough: {
      const TerrainHeight height(t);
      const double elevation = std::max(2 * t.amplitude, 1e-4);
      assets << "  <hfield name=\"cascade_terrain\" nrow=\"" << height.rows() << "\" ncol=\"" << height.rows()
             << "\" size=\"" << t.half_size << " " << t.half_size << " " << elevation << " 0.1\"/>\n";
      geom << "<geom name=\"terrain\" type=\"hfield\" hfield=\"cascade_terrain\" pos=\"0 0 " << -t.amplitude
           << "\"" << common << "/>\n";
      break;
    }
  }
  assets << "</asset>\n";
  geom << "<light name=\"cascade_sun\" directional=\"true\" castshadow=\"true\" pos=\"0 0 6\" "
          "dir=\"-0.3 0.4 -1\" diffuse=\"0.6 0.6 0.6\"/>\n";
  std::string out = robot_xml.substr(0, world_end) + geom.str() +
                    robot_xml.substr(world_end, doc_end - world_end) + assets.str() + robot_xml.substr(doc_end);
  *scene = std::move(out);
  return true;
}

TerrainHeight::TerrainHeight(const TerrainSpec& spec) : spec_(spec) {
  if (spec.kind != TerrainSpec::Kind::kRough) return;
  rows_ = static_cast<int>(std::lround(2 * spec.half_size / kGridStep)) + 1;
  // A sum of plane waves with random directions, phases and wavelengths around the
  // requested one: smooth, isotropic on average, and fixed by the seed.
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> unit(0, 1);
  constexpr int kWaves = 12;
  struct Wave {
    double kx, ky, phase;
  };
  std::vector<Wave> waves;
  for (int i = 0; i < kWaves; ++i) {
    const double dir = 2 * kPi * unit(rng);
    const double lambda = spec.wavelength * (0.6 + 0.8 * unit(rng));
    const double k = 2 * kPi / lambda;
    waves.push_back({k * std::cos(dir), k * std::sin(dir), 2 * kPi * unit(rng)});
  }
  samples_.resize(static_cast<size_t>(rows_) * rows_);
  double peak = 0;
  for (int r = 0; r < rows_; ++r) {
    const double y = -spec.half_size + r * kGridStep;
    for (int c = 0; c < rows_; ++c) {
      const double x = -spec.half_size + c * kGridStep;
      double h = 0;
      for (const Wave& w : waves) h += std::sin(w.kx * x + w.ky * y + w.phase);
      samples_[static_cast<size_t>(r) * rows_ + c] = h;
      peak = std::max(peak, std::abs(h));
    }
  }
  const double scale = peak > 0 ? spec.amplitude / peak : 0;
  for (double& h : samples_) h *= scale;
  min_ = -spec.amplitude;
  max_ = spec.amplitude;
}

double TerrainHeight::operator()(double x, double y) const {
  switch (spec_.kind) {
    case TerrainSpec::Kind::kFlat: return 0;
    case TerrainSpec::Kind::kSlope: {
      const double along = x * std::cos(spec_.slope_heading) + y * std::sin(spec_.slope_heading);
      return along * std::tan(spec_.slope_deg * kPi / 180);
    }
    case TerrainSpec::Kind::kRough: {
      // Bilinear interpolation of the grid, clamped at the edges.
      const double gx = std::clamp((x + spec_.half_size) / kGridStep, 0.0, rows_ - 1.000001);
      const double gy = std::clamp((y + spec_.half_size) / kGridStep, 0.0, rows_ - 1.000001);
      const int c = static_cast<int>(gx), r = static_cast<int>(gy);
      const double fx = gx - c, fy = gy - r;
      return (1 - fy) * ((1 - fx) * Sample(r, c) + fx * Sample(r, c + 1)) +
             fy * ((1 - fx) * Sample(r + 1, c) + fx * Sample(r + 1, c + 1));
    }
  }
  return 0;
}

void TerrainHeight::Normal(double x, double y, double normal[3]) const {
  const double e = 0.02;
  const double dx = ((*this)(x + e, y) - (*this)(x - e, y)) / (2 * e);
  const double dy = ((*this)(x, y + e) - (*this)(x, y - e)) / (2 * e);
  const double n = std::sqrt(dx * dx + dy * dy + 1);
  normal[0] = -dx / n;
  normal[1] = -dy / n;
  normal[2] = 1 / n;
}

void TerrainHeight::FillModel(mjModel* m) const {
  if (spec_.kind != TerrainSpec::Kind::kRough) return;
  const int id = mj_name2id(m, mjOBJ_HFIELD, "cascade_terrain");
  if (id < 0) return;
  const int adr = m->hfield_adr[id];
  const double range = max_ - min_;
  // MuJoCo stores rows along y and columns along x, normalised to [0, 1].
  for (size_t i = 0; i < samples_.size(); ++i) {
    m->hfield_data[adr + i] = static_cast<float>(range > 0 ? (samples_[i] - min_) / range : 0.5);
  }
}

}  // namespace cascade::sim
