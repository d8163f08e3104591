// Real lamp and camera optics for the simulator (docs/simulator.md, "Real optics"):
// what a photo of a lamp shows beyond a uniform disk with a crisp rim.
//  - LampRadiance: brightness across the lamp's emitting disk (a bright centre, a
//    reflector ring, a diffuser's fall-off, an uneven emitter), in the lamp's plane.
//  - GlarePsf: the camera's veiling glare and the lamp's near-field scatter, a wide,
//    heavy-tailed (Moffat) halo around each source. It acts before the readout, on
//    the light of each instant, so the rolling shutter stripes the halo as it stripes
//    the core.
//  - CameraResponse: what happens between the sensor and the stored file: vignetting,
//    the lamps' colour and the white balance, the tone curve.
// All defaults are "off" and leave render_frame's output unchanged, byte for byte.
#pragma once

#include <Eigen/Core>

namespace vlcloc {

// Relative radiance of a lamp's face at normalised radius rho = distance from the
// centre / lamp radius (in the lamp's plane) and angle theta (radians, about the
// lamp's centre from map +x towards +y, minus a per-lamp angle drawn from the
// phase seed, so that each lamp of a map is uneven in its own direction):
//   L = base(rho) * (1 + unevenness * cos(theta))
//       + centre_gain * exp(-rho^2 / (2 centre_width^2))
//       + ring_gain * exp(-(rho - ring_radius)^2 / (2 ring_width^2)),
//   base(rho) = 1 - (1 - edge_level) * rho^2   (a diffuser's fall-off; 1 = flat),
// clamped at >= 0 and multiplied by RenderOptions::lamp_brightness. Defaults: a
// uniform disk (L = 1).
struct LampRadiance {
  double centre_gain = 0.0;   // a bright centre (the LED board behind a diffuser); >= 0
  double centre_width = 0.3;  // lamp radii; > 0
  double ring_gain = 0.0;     // a reflector's bright ring; >= 0
  double ring_radius = 0.85;  // lamp radii, in (0, 1]
  double ring_width = 0.05;   // lamp radii; > 0
  double edge_level = 1.0;    // base level at the rim relative to the centre, [0, 1]
  double unevenness = 0.0;    // amplitude of the angular variation, [0, 1)
  bool is_uniform() const noexcept {
    return centre_gain == 0.0 && ring_gain == 0.0 && edge_level == 1.0 && unevenness == 0.0;
  }
};

// L(rho, theta) above (theta already relative to the lamp's own angle).
double lamp_radiance(const LampRadiance& radiance, double rho, double theta_rad) noexcept;

// Glare point-spread function, applied to every light source's image before the
// readout: light = (1 - halo_fraction) * (G * disk) + halo_fraction * (M * G * disk),
// G the Gaussian optics blur (RenderOptions::blur_sigma_px) and M the normalised
// Moffat profile (Moffat 1969; the standard model of a lens's scattered light and of
// a star's halo):
//   M(r) proportional to (1 + r^2 / halo_width_px^2)^(-halo_beta),
// truncated where it falls to 1/1000 of its peak (at most 400 px) and normalised to
// sum 1 there. halo_beta near 1 is a Lorentzian-like tail (~ r^-2), 3 a short one.
struct GlarePsf {
  double halo_fraction = 0.0;   // share of a source's light in the halo, [0, 1); 0 = no halo
  double halo_width_px = 20.0;  // Moffat core width alpha, pixels; > 0
  double halo_beta = 2.0;       // Moffat tail exponent, > 1
  bool enabled() const noexcept { return halo_fraction > 0.0; }
};

// Radius (pixels) of the truncated halo kernel: alpha * sqrt(1000^(1/beta) - 1),
// at most 400; 0 when the halo is off.
int glare_halo_radius_px(const GlarePsf& glare) noexcept;
// The truncated, normalised halo profile M at distance r_px (0 outside its radius).
double glare_halo_profile(const GlarePsf& glare, double r_px) noexcept;

// Camera output beyond the raw sensor: vignetting (an optical loss: it scales light
// and ambient before the shot noise), colour, then the tone curve after gain, noise and
// clipping: stored value = clip(v)^(1 / gamma).
//   vignetting:  V(p) = (1 + a q^2)^-2, q = |p - principal point| / (distance from the
//   principal point to the farthest image corner), a chosen so that V = 1 -
//   vignetting_loss at that corner (the cos^4 law's shape: cos^4 = (1 + tan^2)^-2).
struct CameraResponse {
  double vignetting_loss = 0.0;  // relative illumination lost at the farthest corner, [0, 1)
  double gamma = 1.0;            // tone curve exponent, [1, 4]; 2.2 is close to sRGB; 1 = linear
  // Per-channel gains (B, G, R) of the lamps' light and of the ambient, when
  // RenderOptions::channels = 3 (a white LED after the white balance is not grey;
  // each channel clips on its own). Ignored for grey output.
  Eigen::Vector3d lamp_colour_bgr = Eigen::Vector3d::Ones();
  Eigen::Vector3d ambient_colour_bgr = Eigen::Vector3d::Ones();
  bool is_identity() const noexcept {
    return vignetting_loss == 0.0 && gamma == 1.0 && lamp_colour_bgr == Eigen::Vector3d::Ones() &&
           ambient_colour_bgr == Eigen::Vector3d::Ones();
  }
};

// V(p) for a pixel at distance q (normalised as above) from the principal point.
double vignetting_factor(const CameraResponse& response, double q) noexcept;

}  // namespace vlcloc
