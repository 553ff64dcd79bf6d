// Stars in the STR image: catalogue directions through the true camera model
// (distortion included) and drawn through the PSF into the image of expected
// photo-electrons.
//
// Flux: a star of magnitude V gives at the aperture the band irradiance
//   E(V) = E0 10^(-0.4 V),
// with E0 the irradiance of a V = 0 star over the detector band. E0 is the
// integral over the band of the zero-magnitude spectral irradiance f_lambda
// interpolated linearly between the UBVRIJ zero points of Bessell, Castelli
// and Plez (1998, A&A 333, 231, Table A2): for 400-1000 nm, E0 = 1.477e-8
// W m^-2. Every star is given the spectrum of a V = 0 star (A0V colours: the
// BSC colour indices are not used), and Radiometry converts E to electrons
// with its grey-band effective wavelength, the same chain as the Moon.
//
// PSF: a Gaussian PSF is integrated over each pixel (separable erf
// differences), so the intensity-weighted centroid of a noise-free star is
// its projected position to ~exp(-2 pi^2 sigma^2) px; a measured kernel is
// placed by bilinear splatting of the point source (first moment exact).
#ifndef LIMBNAV_RENDER_STAR_FIELD_H_
#define LIMBNAV_RENDER_STAR_FIELD_H_

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/render/radiometry.h"
#include "limbnav/render/sensor.h"
#include "limbnav/astro/star_catalog.h"

namespace limbnav {

// Irradiance of a V = 0 star integrated over [band_min_m, band_max_m]
// (Bessell et al. 1998 zero points, piecewise linear in wavelength between
// 366 and 1220 nm) [W m^-2].
double ZeroMagnitudeIrradianceWm2(double band_min_m, double band_max_m);

struct StarFieldOptions {
  double band_min_m = 400e-9;   // detector band, short end [m]
  double band_max_m = 1000e-9;  // detector band, long end [m]
  // Stars fainter than this are not drawn [mag]; the BSC is complete to
  // about V = 6.5, and a V = 7 star gives ~85 e- at 10 ms, below the noise.
  double faintest_vmag = 7.0;
  // Half-size of a Gaussian star stamp [sigma]; energy beyond 5 sigma in
  // either axis is 6e-7 of the star.
  double stamp_radius_sigma = 5.0;
  void Check() const;
};

// A star on the detector.
struct StarImage {
  int hr = 0;         // catalogue number
  double vmag = 0.0;  // V magnitude
  // Unit direction in the camera frame.
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();
  // Distorted pixel position of its centre.
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double electrons = 0.0;  // expected electrons of the whole star
};

// Returns true if the star in direction dir_in_cam (unit) is hidden.
using StarOccluder = std::function<bool(const Eigen::Vector3d& dir_in_cam)>;

// Occluder for a sphere (the Moon) of radius_km centred at center_in_cam_km:
// hides a star if its direction is within asin(R / |c|) of the centre.
StarOccluder SphereOccluder(const Eigen::Vector3d& center_in_cam_km,
                            double radius_km);

// Expected electrons of a star of magnitude vmag: E0 10^(-0.4 V) times
// Radiometry::ElectronsPerIrradiance().
double StarElectrons(double vmag,
                     const Radiometry& radiometry,
                     const StarFieldOptions& options);

// Every catalogue star brighter than faintest_vmag whose image (centre plus
// the PSF stamp) touches the detector and that `occluded` does not hide
// (empty = nothing hidden). Directions are catalogue.stars[i].dir_j2000.
std::vector<StarImage> ProjectStars(const StarCatalog& catalog,
                                    const Eigen::Matrix3d& cam_from_j2000,
                                    const CameraModel& camera,
                                    const Radiometry& radiometry,
                                    const PsfModel& psf,
                                    const StarFieldOptions& options,
                                    const StarOccluder& occluded = {});

// Adds one point source of `electrons` at uv_px through the PSF to the
// CV_64FC1 image (the parts falling outside the image are lost).
void DrawPointSource(const Eigen::Vector2d& uv_px,
                     double electrons,
                     const PsfModel& psf,
                     const StarFieldOptions& options,
                     cv::Mat* electrons_image);

void DrawStars(const std::vector<StarImage>& stars,
               const PsfModel& psf,
               const StarFieldOptions& options,
               cv::Mat* electrons_image);

// ProjectStars + DrawStars; returns the stars drawn.
std::vector<StarImage> RenderStarField(const StarCatalog& catalog,
                                       const Eigen::Matrix3d& cam_from_j2000,
                                       const CameraModel& camera,
                                       const Radiometry& radiometry,
                                       const PsfModel& psf,
                                       const StarFieldOptions& options,
                                       const StarOccluder& occluded,
                                       cv::Mat* electrons_image);

}  // namespace limbnav

#endif  // LIMBNAV_RENDER_STAR_FIELD_H_
