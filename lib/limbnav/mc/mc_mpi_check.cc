// The MPI campaign's determinism check, run by CTest as
//   mpirun --allow-run-as-root --oversubscribe -np N mc_mpi_check DIR
// It runs a 12-run synthetic campaign with N ranks, interrupted after 5
// runs and resumed, then (rank 0) the same campaign in one process on two
// threads, uninterrupted, and compares summary.json (without wall_s) and
// epochs.csv byte for byte. Exit status 0 when they are identical.
#include <glog/logging.h>
#include <mpi.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "limbnav/filter/synthetic.h"
#include "limbnav/mc/mc_mpi.h"
#include "limbnav/mc/mc_test_util.h"
#include "limbnav/mc/synthetic_campaign.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  limbnav::MpiSession mpi(&argc, &argv);
  namespace fs = std::filesystem;
  if (argc != 2) {
    if (mpi.rank() == 0) std::fprintf(stderr, "usage: mc_mpi_check DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  int status = 0;
  try {
    if (mpi.rank() == 0) fs::remove_all(dir);
    MPI_Barrier(MPI_COMM_WORLD);

    limbnav::SyntheticArcOptions arc_options;
    arc_options.num_frames = 289;  // one day keeps the check short
    auto setup = std::make_shared<limbnav::SyntheticCampaignSetup>();
    setup->arc = std::make_shared<const limbnav::SyntheticArc>(
        limbnav::GenerateSyntheticArc(arc_options, 1));
    setup->truth.dynamics.include_srp = true;
    setup->truth.dynamics.area_to_mass_m2_per_kg = 0.01;
    setup->truth.dynamics.reflectivity_cr = 1.3;
    setup->measurements.apply_camera_errors = true;
    const limbnav::RunFunction fn = limbnav::MakeSyntheticRunFunction(setup);

    limbnav::CampaignOptions o;
    o.runs = 12;
    o.seed = 99;
    o.threads = 1;
    o.config = "mpi-check";
    o.fingerprint = setup->Describe();
    o.epochs = limbnav::CampaignEpochsFromFrames(setup->arc->frames);
    o.progress = false;
    o.out_dir = dir / "mpi";
    o.max_new_runs = 5;
    const limbnav::CampaignSummary first = limbnav::RunCampaignMpi(o, fn);
    o.max_new_runs = 0;
    const limbnav::CampaignSummary second = limbnav::RunCampaignMpi(o, fn);
    if (mpi.rank() == 0) {
      o.out_dir = dir / "threads";
      o.threads = 2;
      const limbnav::CampaignSummary single = limbnav::RunCampaign(o, fn);
      const bool same_summary =
          limbnav::testing_util::SummaryWithoutWallTime(dir / "mpi") ==
          limbnav::testing_util::SummaryWithoutWallTime(dir / "threads");
      const bool same_epochs =
          limbnav::ReadFileToString(dir / "mpi" / "epochs.csv") ==
          limbnav::ReadFileToString(dir / "threads" / "epochs.csv");
      const bool ok = !first.complete && first.runs_computed == 5 &&
                      second.complete && second.runs_found == 5 &&
                      second.runs_computed == 7 && single.complete &&
                      same_summary && same_epochs;
      std::printf(
          "mc_mpi_check: %d ranks; interrupted after %d runs, resumed with %d "
          "more; summary.json %s, epochs.csv %s\n",
          mpi.size(),
          first.runs_computed,
          second.runs_computed,
          same_summary ? "identical" : "DIFFERENT",
          same_epochs ? "identical" : "DIFFERENT");
      status = ok ? 0 : 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mc_mpi_check (rank %d): %s\n", mpi.rank(), e.what());
    status = 1;
  }
  MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return status;
}
