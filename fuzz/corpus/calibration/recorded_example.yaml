# limbnav calibration: what the navigation chain knows of its sensor (docs/calibration.md).
format: limbnav-calibration-1
source: preflight
comment: "pre-flight calibration: the truth with one seeded draw of ground-calibration errors"
camera:
  width_px: 1024
  height_px: 1024
  fx_px: 2903.0901139440284
  fy_px: 2903.0901139440284
  skew_px: 0
  cx_px: 510.23203168402591
  cy_px: 512.39244095998549
  k1: -0.12002373054834208
  k2: 0.050044905046978616
  k3: -0.020006935827570987
  p1: 0
  p2: 0
mounting:
  cam_from_body_wxyz: [0.70707312410544154, 0.70714038484946107, 0.0002130337329417501, -0.00016703100176824955]
optics:
  psf_model: gaussian
  psf_sigma_px: 1.0728811503541533
  halo_fraction: 0.011045856205182081
  halo_core_px: 6
  halo_exponent: 1.5
  ghost_fraction: 0.0010309037491674602
  ghost_blur_sigma_px: 8
  ghost_magnification: 1
  stray_fraction: 0.00054550336883851802
  stray_gradient: 0.5
detector:
  bits: 12
  gain_e_per_dn: 20
  bias_dn: 100
  dark_current_e_s: 500
  read_noise_e: 40
  prnu_rms: 0.01
  full_well_e: 80000
radiometry:
  solar_irradiance_1au_w_m2: 750
  aperture_diameter_m: 0.02
  optical_transmission: 0.64528981313441824
  quantum_efficiency: 0.5
  effective_wavelength_nm: 650
str:
  threshold_dn: 200
  max_segments: 2000
  min_length: 1
  window_size_px: 15
moon:
  radius_km: 1737.4000000000001
  photometry: lunar_lambert
  normal_albedo: 0.12
  phase_function: true
  shape: lola_dem
  shape_dir: moon
limb:
  radius_bias_px: 0
  radius_bias_sigma_px: 0
  sun_offset_px: 0
  sun_offset_sigma_px: 0
uncertainty:
  focal_length_px: 1
  principal_point_px: 0.5
  distortion_fraction: 0.001
  misalignment_arcsec: 100
  psf_sigma_fraction: 0.10000000000000001
  flux_fraction: 0.050000000000000003
  halo_ghost_fraction: 0.20000000000000001
  attitude_white_arcsec: 6
  attitude_markov_arcsec: 8
  attitude_markov_tau_s: 1800
