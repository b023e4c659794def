# One service per process (DESIGN.md section 2) plus a test profile.
#   docker-compose -f docker/compose.yaml up orchestrator      # the CI sedimentation case, coupled over tcp
#   docker-compose -f docker/compose.yaml run --rm test        # the test suite in the image
# Results land in results/ at the repository root.

x-bdl: &bdl
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: bdl:latest
  networks: [bdl]

services:
  # The servers see the results at the orchestrator's path: a sand production
  # run has them write their checkpoints into its folder (orchestrator resume).
  lbm:
    <<: *bdl
    command: ["lbm_server", "--bind", "tcp://0.0.0.0:5555"]
    volumes:
      - ../results:/results

  dem:
    <<: *bdl
    # BDL_DEM_BACKEND=liggghts serves the LIGGGHTS backend (the case must say dem.backend: liggghts too).
    command: ["dem_adapter", "--backend", "${BDL_DEM_BACKEND:-native}", "--bind", "tcp://0.0.0.0:5556"]
    volumes:
      - ../results:/results

  orchestrator:
    <<: *bdl
    command:
      - orchestrator
      - run
      - /opt/bdl/cases/ci/sedimentation.yaml
      - --lbm
      - tcp://lbm:5555
      - --dem
      - tcp://dem:5556
      - --out
      - /results/ci_sedimentation
    depends_on: [lbm, dem]
    volumes:
      - ../results:/results

  test:
    <<: *bdl
    profiles: [test]
    command: ["ctest", "--test-dir", "/opt/bdl/build", "-j2", "--output-on-failure"]

networks:
  bdl: {}
