# bdl image: the Debian 12 packages of tools/setup plus a Release build of the
# repository in /opt/bdl/build (executables on PATH from /opt/bdl/build/bin).
# Build from the repository root as context:
#   docker build -f docker/Dockerfile -t bdl .
# or through docker/compose.yaml.
FROM debian:12

# The same package list as a developer machine: run the project's own setup.
COPY tools/setup /opt/bdl/tools/setup
RUN /opt/bdl/tools/setup && rm -rf /var/lib/apt/lists/*

COPY . /opt/bdl
WORKDIR /opt/bdl

# An image may run on another CPU than the one that built it, so -march=native
# is off unless asked for: --build-arg BDL_NATIVE_ARCH=ON.
ARG BDL_NATIVE_ARCH=OFF
# A build/ or results/ folder copied from the host belongs to the host.
RUN rm -rf build results \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBDL_NATIVE_ARCH=${BDL_NATIVE_ARCH} \
 && cmake --build build -j2

ENV PATH=/opt/bdl/build/bin:${PATH}
