#pragma once
/// The accuracy subcommands of `hooke`: `run SCENE --rigid`, `compare`, `study`.
/// Exit codes as in commands.hpp.
namespace hooke::cli {

/// `hooke run ... --rigid`: the rigid reference printed as the run CSV; without --rigid it is cmd_run.
int cmd_run_or_rigid(int argc, char** argv);
/// `hooke compare SCENE [--duration T] [--every S] [--integrator NAME] [--dt H]`.
int cmd_compare(int argc, char** argv);
/// `hooke study SCENE [--integrators LIST] [--dts LIST | --tols LIST] [--duration T] [--out DIR] ...`.
int cmd_study(int argc, char** argv);

}  // namespace hooke::cli
