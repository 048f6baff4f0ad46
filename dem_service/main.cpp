// dem_service: the DEM solver behind the cgcosim protocol. Usage: dem_service --connect ENDPOINT
#include "plumbing/service_loop.hpp"
#include "service.hpp"

int main(int argc, char** argv) {
  cgc::dem_service::DemService service;
  return cgc::plumbing::run_service(argc, argv, service);
}
