# Sourced by scripts/run, test, bench, crosscheck and collisions: puts Debian's python3 first (catkin needs
# it), installs what is missing, and builds into build/ (devel space build/devel).
set -euo pipefail
TRIBO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_HOME="${ROS_HOME:-$TRIBO_ROOT/build/ros_home}"

TRIBO_PACKAGES=(
  build-essential cmake python3 python3-catkin-pkg python3-yaml python3-setuptools catkin
  python3-numpy python3-scipy python3-matplotlib
  ros-core-dev libroscpp-dev librosbag-dev python3-rosbag libroslz4-dev
  ros-message-generation ros-message-runtime
  libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev
  libros-rosgraph-msgs-dev libstd-srvs-dev libtf2-ros-dev libdiagnostic-updater-dev libdiagnostic-msgs-dev
  python3-roslaunch python3-rostest librostest-dev python3-rosparam python3-rostopic rosbash
  python3-tf2-msgs python3-diagnostic-msgs python3-pil libpng-dev zlib1g-dev libfreetype-dev fonts-dejavu-core
  rviz xvfb xauth libgl1-mesa-dri libosmesa6-dev libgl-dev libx11-dev linux-perf python3-rospy
  libeigen3-dev libyaml-cpp-dev libgtest-dev lammps
  munge slurmctld slurmd slurm-client
  clang libclang-rt-14-dev
)

tribo_install() {
  local missing=()
  for p in "${TRIBO_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "tribo_rig: these Debian packages are missing and installing them needs root:" >&2
    echo "  sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  echo "[tribo_rig] installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  DEBIAN_FRONTEND=noninteractive apt-get update -q >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >&2
}

tribo_build() {
  # one build of a tree at a time: two scripts started together (a test run beside a bench) would otherwise
  # run cmake and make over each other in build/ and fail ("cmake failed"); the second waits for the first,
  # then finds its work done. The lock is the open file descriptor, so a killed build leaves none behind.
  mkdir -p "$TRIBO_ROOT/build"
  local lock
  exec {lock}>"$TRIBO_ROOT/build/.build.lock"
  if ! flock -n "$lock"; then
    echo "[tribo_rig] another build of $TRIBO_ROOT is running; waiting for it" >&2
    flock "$lock"
  fi
  echo "[tribo_rig] building in $TRIBO_ROOT/build" >&2
  cmake -S "$TRIBO_ROOT" -B "$TRIBO_ROOT/build" -DCMAKE_BUILD_TYPE=Release >"$TRIBO_ROOT/build.log" 2>&1 \
    || { tail -30 "$TRIBO_ROOT/build.log" >&2; echo "tribo_rig: cmake failed (full log: build.log)" >&2; exit 1; }
  # make's "[ 42%]" lines go to build.log; a progress line per tenth reaches the terminal
  make -C "$TRIBO_ROOT/build" -j"$(nproc)" 2>&1 | tee -a "$TRIBO_ROOT/build.log" | awk -v start="$(date +%s)" '
    match($0, /^\[ *[0-9]+%\]/) {
      percent = substr($0, RSTART + 1, RLENGTH - 3) + 0
      if (percent >= shown + 10) {
        shown = percent - percent % 10
        printf "[tribo_rig] build %3d%% (%d s)\n", shown, systime() - start > "/dev/stderr"
      }
    }'
  [ "${PIPESTATUS[0]}" -eq 0 ] \
    || { grep -E "error|Error" "$TRIBO_ROOT/build.log" | head -30 >&2; echo "tribo_rig: build failed (full log: build.log)" >&2; exit 1; }
  exec {lock}>&-  # (the build is done: another script may build now)
}

TRIBO_BIN="$TRIBO_ROOT/build/devel/lib/tribo_rig"

# runs Debian's python3 on this tree's tools package (src/tribo_tools), whether or not a devel space
# has it: the developer scripts (scripts/bench, crosscheck, collisions) import tribo_tools.lammps
tribo_python() {
  PYTHONPATH="$TRIBO_ROOT/src${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 "$@"
}
