// tinygltf's implementation, compiled once into the library (configured in tiny_gltf.hpp).
// Third-party code: its warnings are switched off for this file alone (CMakeLists.txt), and
// tiny_gltf.h is a system header everywhere else.
#define TINYGLTF_IMPLEMENTATION
#include "tiny_gltf.hpp"
