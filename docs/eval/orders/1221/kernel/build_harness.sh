#!/bin/bash
# build.sh SRC_ROOT BUILD_DIR OUT
S=$1; B=$2; O=$3
g++ -std=c++20 -O2 -g -DNDEBUG -DSTICKSLIP_SOURCE_DIR=\"$S\" -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 \
 -I$S/plant_sim/include -I$S/common/include -I$S/daemon/control/include -I$S/daemon/model/include -I$S/tools/eval/include -I$B/proto/generated -I$S/proto/include -I$S/rt/include -isystem /usr/include/eigen3 \
 /tmp/h1art/mb/mb.cpp -o $O \
 $B/daemon/control/libstickslip_control.a $B/daemon/model/libstickslip_model.a $B/plant_sim/libstickslip_plant.a $B/plant_sim/libstickslip_plant_model.a $B/rt/libstickslip_rt.a $B/common/libstickslip_common.a \
 /usr/lib/x86_64-linux-gnu/libsundials_cvode.so.6.4.1 /usr/lib/x86_64-linux-gnu/libtomlplusplus.so /usr/lib/x86_64-linux-gnu/libnlopt.so.0.11.1 -lm
