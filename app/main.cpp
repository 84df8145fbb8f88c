// splitsph: command line (docs/user-guide.md, "The command line").
//   splitsph run CASE.yaml [--out DIR] [--set key.path=value ...] [--threads N]
//   splitsph kernel-error [--h-over-dx X] [--step S] [--dimension 2|3] [--out DIR]
//   splitsph keys [--reference FILE] [--markdown FILE]
//   splitsph plan CASE.yaml --ranks N [--set key.path=value ...] [--json] [...] (app/plan_cmd.hpp)
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/kernel_error_cmd.hpp"
#include "app/keys_cmd.hpp"
#include "app/plan_cmd.hpp"
#include "app/runner.hpp"
#include "mpi/comm.hpp"
#include "src/version.hpp"

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  int code = 0;
  {
    sph::mpi::Comm comm;
    CLI::App app{"splitsph: SPH for free-surface flow with dynamic particle refinement"};
    app.set_version_flag("--version", std::string(sph::version()));
    app.require_subcommand(1);

    sph::app::RunOptions run;
    auto* cmd_run = app.add_subcommand("run", "run a case");
    cmd_run->add_option("case", run.case_file, "case file (YAML)")->required();
    cmd_run->add_option("--out", run.out_dir, "output folder (default out/<case name>)");
    cmd_run->add_option("--set", run.overrides, "override a case key: key.path=value (repeatable)");
    cmd_run->add_option("--threads", run.threads, "OpenMP threads per rank")->check(CLI::PositiveNumber);
    cmd_run->add_flag("--quiet", run.quiet, "no progress output");
    cmd_run->add_option(
        "--restart", run.restart,
        "continue from a checkpoint file, or 'latest' (the newest one in the output folder that passes its "
        "checks)");

    sph::KernelErrorOptions ke;
    auto* cmd_ke =
        app.add_subcommand("kernel-error", "kernel-gradient error map E(epsilon, alpha) (paper Fig. 1)");
    cmd_ke->add_option("--h-over-dx", ke.h_over_dx, "h0 / d_ref of the parent particle")
        ->capture_default_str();
    cmd_ke->add_option("--step", ke.step, "grid step in epsilon and alpha")->capture_default_str();
    cmd_ke->add_option("--dimension", ke.dimension, "2: square pattern (4 daughters); 3: cube pattern (8)")
        ->check(CLI::IsMember({2, 3}))
        ->capture_default_str();
    cmd_ke->add_option("--out", ke.out_dir, "output folder")->capture_default_str();
    bool no_png = false;
    cmd_ke->add_flag("--no-png", no_png, "write the CSV only");

    sph::KeysOptions keys;
    auto* cmd_keys = app.add_subcommand(
        "keys", "the case keys from the schema: a Markdown table on stdout, or the files below");
    cmd_keys->add_option("--reference", keys.reference, "write cases/reference.yaml here");
    cmd_keys->add_option("--markdown", keys.markdown, "write docs/case_keys.md here");

    sph::app::PlanOptions plan;
    auto* cmd_plan = app.add_subcommand(
        "plan", "dry run of the domain decomposition on N ranks, without particles (docs/hpc.md)");
    cmd_plan->add_option("case", plan.case_file, "case file (YAML)")->required();
    cmd_plan->add_option("--ranks", plan.ranks, "ranks of the run")
        ->required()
        ->check(CLI::Range(1, 1 << 30));
    cmd_plan->add_option("--set", plan.overrides, "override a case key: key.path=value (repeatable)");
    cmd_plan->add_flag("--json", plan.json, "one JSON object on stdout");
    cmd_plan->add_option("--from", plan.from, "a snapshot whose particle positions replace the case's scene");
    cmd_plan->add_option("--then", plan.then,
                         "a later snapshot: the second state, rebalanced from the first");
    cmd_plan->add_option("--replicate", plan.replicate,
                         "K copies of the particles tiled over K tanks (or per axis: AxB, AxBxC)");
    cmd_plan
        ->add_option("--wave-box", plan.wave_box,
                     "the second state's splitting wave: the box lower,upper (default: the case's refinement "
                     "zones, else the upper right quarter of the scene)")
        ->delimiter(',');
    cmd_plan
        ->add_option("--wave-factor", plan.wave_factor,
                     "particles per particle in the wave (default 2^dimension)")
        ->check(CLI::PositiveNumber);
    cmd_plan
        ->add_option("--cores-per-node", plan.cores_per_node,
                     "the halo per node for each ranks-per-node x threads-per-rank filling C cores")
        ->check(CLI::Range(1, 1 << 20));
    cmd_plan->add_flag("--no-metis", plan.no_metis,
                       "partition as the run does when METIS fails: slabs, and rebalances that keep the map");
    cmd_plan->add_option("--nodes", plan.nodes, "nodes for --cores-per-node (default ranks / cores per node)")
        ->check(CLI::Range(1, 1 << 24));

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      code = comm.root() ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
      if (code != 0) code = 2;
      return code;
    }
    if (*cmd_run) {
      code = sph::app::run_main(comm, run);
    } else if (*cmd_ke) {
      ke.png = !no_png;
      code = comm.root() ? sph::kernel_error_main(ke) : 0;
    } else if (*cmd_plan) {
      code = sph::app::plan_main(comm, plan);
    } else if (*cmd_keys) {
      code = comm.root() ? sph::keys_main(keys) : 0;
    }
  }
  return code;
}
