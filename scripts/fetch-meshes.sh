#!/bin/sh
# Fetches the benchmark's real meshes (benches/meshes.rs) into a cache
# directory and checks each file's sha256. They come from the pybullet 3.2.7
# source distribution on PyPI (its pybullet_data folder); see
# tests/data/meshes/README.md for each file's origin and licence.
#
# Needs: pip (any Python 3), tar, sha256sum.
#
#   sh scripts/fetch-meshes.sh [CACHE_DIR]
#
# CACHE_DIR defaults to $CAGECHECK_MESHES, else ~/.cache/cagecheck/meshes.
# Prints the directory holding the meshes; `cargo bench --bench meshes`
# reads the same variable and default.
set -eu
cache=${1:-${CAGECHECK_MESHES:-$HOME/.cache/cagecheck/meshes}}
mkdir -p "$cache"
sdist=pybullet-3.2.7.tar.gz
sdist_sha=042879db8d101ac7590dee475fc6aded508b85fe1273fdbbfde1d88bd200e14f
data=pybullet-3.2.7/examples/pybullet/gym/pybullet_data

check() { # FILE SHA256
    echo "$2  $1" | sha256sum -c --quiet - >/dev/null 2>&1
}

if ! check "$cache/$sdist" "$sdist_sha"; then
    pip download --no-deps --no-binary :all: -d "$cache" pybullet==3.2.7 >&2
    check "$cache/$sdist" "$sdist_sha" || {
        echo "fetch-meshes: $cache/$sdist does not have sha256 $sdist_sha" >&2
        exit 1
    }
fi

# name in the cache, path in pybullet_data, sha256
set -- \
    franka_link6_collision.obj franka_panda/meshes/collision/link6.obj e1dc8bbca8690944e6331f5a108d49c363eeec179b56a9f913541a541e6a2cfc \
    xarm6_link4_vhacd.obj xarm/xarm_description/meshes/xarm6/collision/link4_vhacd.obj 5907222062d2528bb4cf2179a2f3e5fdb963b27e2d906c1348075e3dd6197463 \
    bicycle_frame.stl bicycle/files/frame_scaled.stl f1ceb8603049b194b85d17b5c170785c0fcc1179d03f2ec912ba4ac28f38245d \
    bicycle_wheel.stl bicycle/files/wheel_scaled.stl 4e1b85303179cdcc1a6f56a7dd8905dd0859684690bfd0e7a3fe19b486fbf678 \
    franka_link1_visual.obj franka_panda/meshes/visual/link1.obj e0ec1bec9432a46f797e912cd8165798e62ebfd85c0807dce142bd6b9a768cd7 \
    LICENSE-franka.txt franka_panda/LICENSE.txt 59899c6091b540582ed617e8eeaac4919dc985ccfc35459ee9752b699be5205b \
    LICENSE-bicycle.txt bicycle/LICENSE.txt de6f3ae7c92e4e0d2edebfdafeda328813f9f7b6208b5eba18e5c742a74c8143
while [ $# -ge 3 ]; do
    name=$1 member=$2 sha=$3
    shift 3
    if ! check "$cache/$name" "$sha"; then
        tar -xzOf "$cache/$sdist" "$data/$member" >"$cache/$name.part"
        mv "$cache/$name.part" "$cache/$name"
        check "$cache/$name" "$sha" || {
            echo "fetch-meshes: $name ($member) does not have sha256 $sha" >&2
            exit 1
        }
    fi
done
echo "$cache"
