# The three processes of a run, each in its own container (docker-compose or podman-compose):
#   scripts/keys compose/keys           # once: the CURVE key pairs, read here as secrets
#   CGC_SCENE=falling_particle.yaml docker-compose -f compose/compose.yaml up --build
# The coupler binds tcp on every address of its container with CURVE; dem and fluid
# connect to it by its service name. Each container sees only its own secret key and the
# public keys it needs, under /run/secrets. run.h5 and summary.json go to the `out` volume
# (./out beside this file unless CGC_OUT names another directory). CGC_SCENE names a
# scene of scenes/ (copied into the image); CGC_ARGS adds coupler options (--set key=value).
# (`${CGC_ARGS:- }`, not `${CGC_ARGS:-}`: podman-compose 1.0.3 of Debian 12 leaves a default
# that is empty unsubstituted, and the coupler would get the text `${CGC_ARGS:-}`.)
# Validated by tests/scripts/test_compose.sh (docker-compose config); run for real with
# podman-compose and compared with a local run by compose/run_local (README, Containers).
# podman-compose 1.0.3 ignores the volume's driver_opts: compose/run_local creates the
# volume PROJECT_out as declared below (a bind of CGC_OUT) before `podman-compose up`.
version: "3.8"

x-image: &image
  image: cgcosim:latest

services:
  coupler:
    <<: *image
    build:
      context: ..
      dockerfile: compose/Containerfile
    command: >-
      coupler /scenes/${CGC_SCENE:-falling_particle.yaml} --out /out/${CGC_RUN:-run}
      --endpoint tcp://0.0.0.0:5555 --keys /run/secrets ${CGC_ARGS:- }
    secrets:
      - source: coupler_key
        target: coupler.key
      - source: dem_pub
        target: dem.pub
      - source: fluid_pub
        target: fluid.pub
    volumes:
      - out:/out
    networks: [run]

  dem:
    <<: *image
    command: dem_service --connect tcp://coupler:5555 --keys /run/secrets
    secrets:
      - source: dem_key
        target: dem.key
      - source: coupler_pub
        target: coupler.pub
    depends_on: [coupler]
    networks: [run]

  fluid:
    <<: *image
    command: fluid_service --connect tcp://coupler:5555 --keys /run/secrets
    secrets:
      - source: fluid_key
        target: fluid.key
      - source: coupler_pub
        target: coupler.pub
    depends_on: [coupler]
    networks: [run]

networks:
  run: {}

volumes:
  out:
    driver: local
    driver_opts:
      type: none
      o: bind
      device: ${CGC_OUT:-./out}

secrets:
  coupler_key:
    file: ${CGC_KEYS:-./keys}/coupler.key
  coupler_pub:
    file: ${CGC_KEYS:-./keys}/coupler.pub
  dem_key:
    file: ${CGC_KEYS:-./keys}/dem.key
  dem_pub:
    file: ${CGC_KEYS:-./keys}/dem.pub
  fluid_key:
    file: ${CGC_KEYS:-./keys}/fluid.key
  fluid_pub:
    file: ${CGC_KEYS:-./keys}/fluid.pub
