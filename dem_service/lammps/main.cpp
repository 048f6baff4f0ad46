// dem_lammps: the DEM half of the cgcosim protocol on LAMMPS, over MPI (scene dem.engine:
// lammps). Usage: mpirun -np N dem_lammps --connect ENDPOINT (scripts/run --dem-ranks N
// starts it so). Rank 0 talks to the coupler and drives the other ranks (engine.hpp).
#include <mpi.h>

#include <exception>

#include "core/error.hpp"
#include "core/log.hpp"
#include "engine.hpp"
#include "plumbing/service_loop.hpp"
#include "service.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int code = cgc::kExitOk;
  try {
    cgc::dem_lammps::Engine engine(MPI_COMM_WORLD);
    if (engine.leader()) {
      cgc::dem_lammps::LammpsService service(engine);
      code = cgc::plumbing::run_service(argc, argv, service);
      engine.stop();
    } else {
      engine.follow();
    }
  } catch (const std::exception& e) {
    cgc::log::init("dem");
    cgc::log::error(e.what());
    code = cgc::kExitRunFailed;
  }
  MPI_Finalize();
  return code;
}
