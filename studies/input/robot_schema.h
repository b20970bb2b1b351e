#pragma once
// The robot file's schema: one MapSpec per mapping (studies/input/schema.h). robot_file.cpp checks
// each mapping against its spec before it reads it; docs/reference.md is generated from them.

#include <vector>

#include "studies/input/schema.h"

namespace stewie::studies::robot_schema {

const MapSpec& root();
const MapSpec& layout();
const MapSpec& servo();
const MapSpec& pwm();
const MapSpec& shaft();
const MapSpec& capacity();
const MapSpec& allowables();
const MapSpec& tessellation();
const MapSpec& bodies();
const MapSpec& body();
const MapSpec& part();
const MapSpec& shape();
const MapSpec& box();
const MapSpec& cylinder();
const MapSpec& tube();
const MapSpec& sphere();
const MapSpec& step();
const MapSpec& mesh();
const MapSpec& section();
const MapSpec& rectangle();
const MapSpec& circle();
const MapSpec& section_tube();
const MapSpec& structure();
/// servo_shaft, elbow or ball
const MapSpec& joint(const char* which);
const MapSpec& imus();
const MapSpec& imu();
const MapSpec& clearance();

/// Every mapping, in the order docs/reference.md lists them.
std::vector<const MapSpec*> all();

}  // namespace stewie::studies::robot_schema
