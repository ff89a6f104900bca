# Sourced by the build scripts: sets cache_args so that CMake compiles through ccache when it is usable.
# Paths under the checkout are hashed relative to it (and the working directory not at all), so every
# clone of the project shares one cache: a fresh clone rebuilds in a fraction of the time. The cost is
# that debug info may name another clone's directory. VCALIB_CCACHE=0 compiles without it.
cache_args=(-DCMAKE_C_COMPILER_LAUNCHER= -DCMAKE_CXX_COMPILER_LAUNCHER=)
if [ "${VCALIB_CCACHE:-1}" != 0 ] && command -v ccache > /dev/null; then
  ccache_dir=$(ccache --get-config cache_dir 2> /dev/null || true)
  if [ -n "$ccache_dir" ] && mkdir -p "$ccache_dir" 2> /dev/null && [ -w "$ccache_dir" ]; then
    export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=true
    cache_args=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
fi
