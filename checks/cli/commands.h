#pragma once
/// @file
/// Sub-commands of the `shoal` tool. Each registers its options on the app and returns the
/// action to run when the sub-command is chosen; the action returns the exit code.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace shoal::cli {

using Action = std::function<int()>;

/// `shoal scenarios`: lists the built-in scenarios.
Action AddScenariosCommand(CLI::App& app);

/// `shoal simulate <scenario|file.yaml> [--out DIR] [--set key=value]... [--print-scenario]`.
Action AddSimulateCommand(CLI::App& app);

/// `shoal certify <scenario|file.yaml> [--out cert.json] ...`: Prop. 4.2 certificate.
Action AddCertifyCommand(CLI::App& app);

/// `shoal recheck cert.json`: recompute and compare every claim of a certificate.
Action AddRecheckCommand(CLI::App& app);

/// `shoal export-coq cert.json DIR [--check]`: a Prop. 4.2 certificate's leaf cover as a Coq proof
/// (proofs/prop42.md); with --check, coqc checks it.
Action AddExportCoqCommand(CLI::App& app);

/// `shoal geometry <scenario|file.yaml> [--out DIR] [--min-separation R] ...` (docs/geometry.md).
Action AddGeometryCommand(CLI::App& app);

/// `shoal worst-case <scenario|file.yaml> --out DIR [--budget-s N] [--starts K] [--objective ...]`
/// (docs/worst-case.md).
Action AddWorstCaseCommand(CLI::App& app);

/// `shoal tune <scenario|file.yaml> [--k LO,HI] [--n LO,HI] [--delta LO,HI] ...`: certified gains.
Action AddTuneCommand(CLI::App& app);

/// `shoal montecarlo <scenario|file.yaml> [--runs N] [--seed BASE] [--loss P] [--outliers P] ...`:
/// seeded Monte Carlo over the Ch. 6 realism (docs/montecarlo.md); exit 1 if a run diverged.
Action AddMonteCarloCommand(CLI::App& app);

/// `shoal report [--out DIR] [--full] ...`: the main job (simulate, certify, worst case, geometry,
/// tune, and the thesis's gains against the tuned ones) into DIR/report.md (docs/report.md).
Action AddReportCommand(CLI::App& app);

/// `shoal soak [--out DIR] [--short] [--seeds N] [--fault KIND=LEVELS]...`: the fault-injection
/// soak (docs/soak.md); exit 1 if its acceptance fails.
Action AddSoakCommand(CLI::App& app);

/// Runs a whole `shoal` command line (args[0] is the program name) in this process and returns
/// its exit code; errors are printed to std::cerr as by the tool (commands::RunGuarded).
int RunCommandLine(const std::vector<std::string>& args);

}  // namespace shoal::cli
