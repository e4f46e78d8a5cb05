#pragma once
/// @file
/// `shoal geometry` as a library call: every geometry check of a simulated scenario, and its
/// outputs (geometry.json and SVG figures). See docs/geometry.md.
///
/// - Separation: continuous-time closest approach of every pair of footprints
///   (CalcMissionSeparation), against an optional safety radius.
/// - Formation design: minimum target distance over the leader's turn radii (CheckFormationDesign).
/// - Certified separation: each vehicle's ball |e| <= rho + |delta| from proofs::CertifyProp42
///   under stated input bounds, grown by its footprint, proven apart with exact predicates
///   (CheckBallSeparation).
/// - Range-only geometry: exact disambiguation bit, circle intersection angle and GDOP, weak
///   stretches (AnalyseRangeFollower).
/// - Acoustic reach of the GCV (CheckAcousticReach).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "checks/bounds/input_bounds.h"
#include "checks/geometry/formation_design.h"
#include "checks/geometry/range_geometry.h"
#include "checks/geometry/separation.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"

namespace shoal::geometry {

/// Bounds on the Prop. 4.2 input components of one vehicle (see proofs/prop42.h): given ones
/// (options), or the values of the one input-bound policy (checks/bounds/input_bounds.h).
struct InputBounds {
  double u_tilde{0.0};  ///< |Gamma [u - u_d, r - r_d]| / |Gamma|
  double v{0.0};        ///< |v| (m/s)
  double d_tilde{0.0};  ///< |d - d_hat| (m/s)
  double w{-1.0};       ///< |w| of (4.12) used directly when >= 0 (every component measured)
};

struct CertifyOptions {
  bool enabled{true};
  double theta{0.9};          ///< theta of Prop. 4.2, in (0, 1)
  double inner_factor{1.05};  ///< Prop42Inputs::inner_factor
  int max_boxes{400000};
  /// The proof covers [from, end]: after the start-up transient (s), >= 0.
  double from{60.0};
  /// Measured bounds are multiplied by this (>= 1) before they are used.
  double bound_factor{checks::kDefaultBoundFactor};
  /// Bounds given for every vehicle (each component NaN = measured or by construction).
  InputBounds all{NAN, NAN, NAN, -1.0};
  /// Bounds given per vehicle name (override `all`; NaN components fall back).
  std::map<std::string, InputBounds> per_vehicle;
};

struct GeometryOptions {
  Footprint footprint;                          ///< every vehicle's, unless in `footprints`
  std::map<std::string, Footprint> footprints;  ///< per vehicle name
  std::optional<double> min_separation;         ///< safety radius (m)
  double search_radius{50.0};                   ///< SeparationOptions::search_radius (m)
  double min_turn_radius{NAN};            ///< design check (m); NaN = the mission's tightest arc
  double weak_angle{0.2617993877991494};  ///< weak localisation below this (rad; 15 deg)
  double acoustic_range{50.0};            ///< m
  std::string gcv;                        ///< "" = the vehicle most often named as relay
  CertifyOptions certify;
};

/// @throws ParameterError naming the option for any bad value.
void ValidateGeometryOptions(const GeometryOptions& options, const Scenario& scenario);

/// One vehicle's certified ball.
struct VehicleBall {
  std::string name;
  InputBounds bounds;
  /// "bound.u_tilde", "bound.v", "bound.d_tilde" (and "bound.w" when used) -> where from
  std::map<std::string, proofs::Provenance> provenance;
  std::string prop42_verdict;  ///< "passed", "failed", "inconclusive", or "not applicable"
  std::string prop42_detail;
  double ultimate_bound_e{NAN};  ///< certified |e| bound (m), Prop. 4.2 conclusion
  double circumradius{0.0};      ///< footprint (m)
  double chord_allowance{0.0};   ///< target path vs its chords between samples (m), measured
  double radius{NAN};            ///< ultimate_bound_e + circumradius + chord_allowance (m)
  double max_e_after_from{0.0};  ///< measured max |e| on [from, end] (m)
  double t_max_e{0.0};
};

struct CertifiedSeparation {
  std::string verdict;  ///< "passed", "failed", "inconclusive"
  /// When passed: "conditional" (the balls' input bounds and the chord allowance are measured or
  /// assumed; no ball is proved yet, docs/closed-loop.md); else "".
  std::string standing;
  std::vector<std::string> rests_on;  ///< "<vehicle> bound.<name> (<source>)" of a conditional one
  std::string detail;
  double from{0.0};
  std::vector<VehicleBall> balls;
  BallSeparationResult proof;
  bool proof_ran{false};
  std::vector<std::string> assumptions;
};

struct RangeFollowerReport {
  int follower{0}, leader1{0}, leader2{0};  ///< vehicle indices
  RangeFollowerGeometry geometry;
};

struct AcousticReport {
  int gcv{-1};  ///< vehicle index, -1 when the scenario has no relay
  double range{0.0};
  std::vector<int> served;         ///< vehicle indices
  std::vector<ReachResult> reach;  ///< per served vehicle
  long violations{0};
};

struct GeometryReport {
  std::string scenario;
  std::string title;  ///< the scenario's title, or its name when it has none
  std::vector<std::string> names;
  Tracks tracks;
  SeparationOptions separation_options;
  SeparationReport separation;
  FormationDesignReport design;
  double weak_angle{0.0};
  std::vector<RangeFollowerReport> ranges;
  AcousticReport acoustic;
  std::optional<CertifiedSeparation> certified;
  bool diverged{false};

  bool separation_violated() const { return !separation.violations.empty(); }
  /// 0 when every check passed (weak localisation is a warning, an inconclusive certificate
  /// too); 1 when the safety radius is violated, the certified separation failed, the
  /// acoustic reach is violated or the run diverged.
  int ExitCode() const;
};

/// Runs every check on a simulated scenario. @throws ParameterError for bad options.
GeometryReport AnalyseGeometry(const Scenario& scenario, const SimulationResult& result,
                               const GeometryOptions& options);

/// The scenario's tracks with the options' footprints (positions x, y and heading psi).
Tracks MakeTracks(const Scenario& scenario, const SimulationResult& result,
                  const GeometryOptions& options);

/// geometry.json: every check's result; non-finite numbers are null.
std::string FormatGeometryJson(const GeometryReport& report);

/// Writes geometry.json, geometry.svg (paths with the closest approaches and the weak
/// localisation stretches, separation per pair, conditioning), closest_approaches.svg and
/// conditioning.svg into dir (created). Returns the paths written.
std::vector<std::string> WriteGeometryOutputs(const GeometryReport& report, const std::string& dir);

}  // namespace shoal::geometry
