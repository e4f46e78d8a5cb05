#pragma once
/// @file
/// The simulation of the implementation of Ch. 6 (Fig. 6.2): each vehicle's continuous plant
/// is integrated with RK4 at the scenario's dt under a zero-order hold of the torques its
/// on-board loop (core/sim/trial_vehicle.h) computes at the realism's control rate from its
/// own sensors and the messages of the acoustic TDMA network. Every random draw comes from
/// streams derived from realism.seed, so a seed gives a bit-for-bit identical run.
///
/// The time series has the continuous simulation's columns, where e and pd are the TRUE
/// tracking error and target (the target a follower with perfect information would have),
/// then the follower signals, then TrialSignals(role) (core/sim/signals.h): what the vehicle
/// believes.

#include <string>
#include <vector>

#include "core/sim/simulation.h"

namespace shoal {

/// Runs a scenario with realism.enabled (Simulate dispatches here).
/// @throws ParameterError if it fails ValidateScenario or realism is off.
SimulationResult SimulateSeaTrial(const Scenario& scenario,
                                  const SimulationProgress& progress = {});

}  // namespace shoal
