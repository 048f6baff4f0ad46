// fluid_service: the gas solver behind the cgcosim protocol. Usage: fluid_service --connect ENDPOINT
#include "plumbing/service_loop.hpp"
#include "service.hpp"

int main(int argc, char** argv) {
  cgc::fluid_service::FluidService service;
  return cgc::plumbing::run_service(argc, argv, service);
}
