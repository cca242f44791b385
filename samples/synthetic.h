// Synthetic gonioreflectometer data: measurement designs that mimic instruments, noise
// models, and the generation of a Dataset from known model parameters.
//
// A design is a list of (theta_i, phi_i, theta_o, phi_o) in degrees, local frame
// (phi = 0 along the nominal scratch direction, frame.h). Every design shares three options:
//   - retro_cone: a sample whose view lies within this angle of the light (strictly less)
//     is dropped, as a real instrument cannot put the detector on the source (0 keeps all);
//   - grazing: that many extra same-side grazing samples, theta_i and theta_o uniform in
//     [70, min(89.9, theta_ceiling)] degrees, phi_i uniform in [0, 360),
//     phi_o - phi_i uniform in [-60, 60] (the regime of docs/models.md, claim 2);
//   - theta_ceiling (default 89.9, must be < 90): polar angles of regular designs above it
//     are clamped to it, random ones are drawn below it. At 90 degrees every model intensity
//     is 0 and the model BRDF (I / cos theta_i) is undefined.
//
// Designs (phi values are reported in [0, 360); physically identical samples of the regular
// designs, e.g. theta = 0 at several azimuths, appear once):
//   grid    full 4D grid: theta = 0, theta_step, ... <= theta_max for light and view, phi = 0,
//           phi_step, ... < 360 (theta = 0 once, at phi = 0).
//   planes  for each phi_i in plane_phi_i and theta_i = 0, theta_step, ... <= theta_max: view
//           scans theta_o = 0, scan_step, ... <= theta_max in the incidence plane (phi_o =
//           phi_i + 180, the specular side, and phi_o = phi_i, the back side) and the cross
//           plane (phi_o = phi_i +- 90).
//   utia    the UTIA gonioreflectometer grid: theta 0..75 step 15, phi step 7.5, for light and
//           view (the normal direction once instead of 48 times).
//   halfdiff a full 4D grid in Rusinkiewicz's half/difference angles, dense near the specular
//           peak as gonioreflectometers that resolve narrow lobes are: theta_h = 90 (k/rings)^2
//           for k = 0 .. rings-1, phi_h and phi_d = 0, phi_step, ... < 360, theta_d = 0,
//           theta_step, ... <= theta_max; geometries with light or view above theta_ceiling
//           are dropped.
//   random  `count` samples, light and view each uniform in solid angle over the cap
//           theta <= min(theta_max, theta_ceiling); retro-cone draws are redrawn, so exactly
//           `count` samples result.
//   lights  a gonioreflectometer with a few fixed lights: one light at each (theta_i in
//           light_theta, phi_i in plane_phi_i), `count` samples in all shared evenly among
//           them (the first lights take one more where they do not divide), each view uniform
//           in solid angle over the cap theta <= min(theta_max, theta_ceiling), retro-cone
//           draws redrawn.
//
// Noise is applied to the BRDF value f (1/sr) of each channel as one Gaussian draw whose
// variance is the sum of the enabled terms (independent sources add variances):
//   sigma^2 = (relative * f)^2 + floor^2 + photon_gain * max(f, 0).
//   relative     relative Gaussian noise, sigma = relative * |f|;
//   floor        additive noise floor, sigma = floor (1/sr);
//   photon_gain  photon counting: a detector that counts N ~ Poisson(f / g) photons, g being
//                the BRDF of one count (1/sr per count), reports g N, whose variance is g f;
//                approximated by a Gaussian of that variance (good for f / g >> 1; values
//                may go negative at low counts, as background-subtracted data do).
// Outliers: each sample (all channels together, like a glint or a dropped frame) is an
// outlier with probability outlier_fraction. kMultiply multiplies the noisy value by
// outlier_factor; kReplace replaces it by a uniform draw in [0, max true value of that
// channel over the dataset]. Recorded sigmas are the nominal ones (outliers are not known to
// the data), their rows are listed in SynthesisLog.
//
// Determinism: random numbers come from std::mt19937_64 (its output is fixed by the C++
// standard) through the distributions implemented here, with separate streams for the
// design and the noise, both derived from the seed. The same seed, inputs and C library
// give the same bits.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "brdf/frame.h"
#include "brdf/params.h"
#include "samples/dataset.h"

namespace anisofit {

// One measurement geometry, degrees.
struct SampleAngles {
  double theta_i, phi_i, theta_o, phi_o;
};

enum class DesignKind { kGrid, kPlanes, kUtia, kRandom, kHalfDiff, kLights };

std::string_view design_kind_name(
    DesignKind kind);  // "grid", "planes", "utia", "random", "halfdiff", "lights"
DesignKind design_kind_from_name(std::string_view name);  // throws Error

// The options of a design beyond its kind (the Design fields below) and which designs use
// them: a tool refuses an option the chosen design does not use rather than ignore it.
enum class DesignOption {
  kThetaStep,
  kPhiStep,
  kThetaMax,
  kRings,
  kScanStep,
  kPlanePhiI,
  kCount,
  kLightTheta
};
bool design_uses(DesignKind kind, DesignOption option);

struct Design {
  DesignKind kind = DesignKind::kGrid;
  double theta_step = 15.0;  // grid: light and view polar step; planes: incidence step (deg)
  double phi_step = 30.0;    // grid: azimuth step (deg)
  double theta_max = 90.0;   // grid, planes, random: largest polar angle (deg)
  double scan_step = 5.0;    // planes: view polar step along each scan (deg)
  std::vector<double> plane_phi_i = {0.0, 45.0, 90.0};  // planes, lights: light azimuths (deg)
  std::size_t count = 1000;                             // random, lights: number of samples
  std::vector<double> light_theta = {30.0, 50.0};       // lights: light polar angles (deg)
  std::size_t rings = 24;                               // halfdiff: number of theta_h values
  // Shared by every design (see the top of this file).
  double retro_cone = 5.0;      // deg, in [0, 90)
  std::size_t grazing = 0;      // extra same-side grazing samples
  double theta_ceiling = 89.9;  // deg, in (0, 90)
};

// Refuses impossible designs (non-positive steps, angles out of range, empty plane list,
// more than 1e8 samples, a ceiling too low for grazing samples). Throws Error.
void validate(const Design& design);

// The design's sample geometries, in a fixed order: the design itself, then the grazing
// samples. `seed` drives random and grazing samples only. Validates first. `interrupted` is
// asked every few thousand samples (core/interrupt.h): true stops, throwing Interrupted.
std::vector<SampleAngles> design_samples(const Design& design, std::uint64_t seed,
                                         const std::function<bool()>& interrupted = {});

enum class OutlierMode { kMultiply, kReplace };

std::string_view outlier_mode_name(OutlierMode mode);       // "multiply", "replace"
OutlierMode outlier_mode_from_name(std::string_view name);  // throws Error

struct Noise {
  double relative = 0.0;          // sigma = relative * |f|
  double floor = 0.0;             // sigma = floor, 1/sr
  double photon_gain = 0.0;       // sigma^2 = photon_gain * max(f, 0), photon_gain in 1/sr
  double outlier_fraction = 0.0;  // in [0, 1]
  OutlierMode outlier_mode = OutlierMode::kMultiply;
  double outlier_factor = 10.0;  // kMultiply only, > 0
  bool record_sigma = false;     // store the nominal sigma in the Dataset
};

// Refuses negative or non-finite terms, a fraction outside [0, 1], factor <= 0. Throws Error.
void validate(const Noise& noise);

// Nominal standard deviation of the noise added to a true BRDF value f (1/sr).
double noise_sigma(const Noise& noise, double f);

// Random numbers with distributions fixed here, so streams are reproducible across
// standard-library versions.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(seed) {}
  double uniform();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);  // [lo, hi)
  double gaussian();                     // standard normal, Box-Muller
 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Seeds of the independent streams derived from a user seed (splitmix64 of seed and stream).
std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream);

// What synthesize() did besides producing the samples.
struct SynthesisLog {
  std::vector<std::size_t> outlier_rows;  // indices of the samples made outliers
  std::size_t negative_values = 0;        // BRDF values < 0 after noise (kept)
};

// Evaluates the model at every sample of the design (brdf/params.h intensity(), converted by
// units.h brdf_from_intensity) and applies the noise. channels = params.channels.
// Throws Error for invalid parameters, design or noise, and when record_sigma is asked but
// some sample would get sigma <= 0 (a true value of 0 with relative-only noise: add a floor);
// Interrupted when `interrupted`, asked every few thousand samples, answers true.
Dataset synthesize(const ModelParams& params, const Design& design, const Noise& noise,
                   std::uint64_t seed, SynthesisLog* log = nullptr,
                   const std::function<bool()>& interrupted = {});

// The true BRDF (1/sr) of each channel for unit local directions l (light) and v (view).
using BrdfOfDirections =
    std::function<std::array<double, kMaxChannels>(const Vec3<double>& l, const Vec3<double>& v)>;

// The same for any reflection model given as a function (e.g. samples/reference_models.h):
// the design, noise, outliers, seeds and log exactly as above; model_name goes into the
// dataset's source. Throws Error for channels other than 1 or 3, an invalid design or noise.
Dataset synthesize(const BrdfOfDirections& brdf, int channels, const std::string& model_name,
                   const Design& design, const Noise& noise, std::uint64_t seed,
                   SynthesisLog* log = nullptr, const std::function<bool()>& interrupted = {});

}  // namespace anisofit
