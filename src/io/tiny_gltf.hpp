// tinygltf as bihrt builds it: JSON and buffers only, no image decoding or writing and no
// external image files. The class's layout depends on these macros, so every file that
// includes tiny_gltf.h includes it through this header (ODR).
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
