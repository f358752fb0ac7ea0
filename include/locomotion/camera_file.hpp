// SPDX-License-Identifier: LGPL-2.1-or-later
// Camera files of every form: the one place that tells the formats apart and calls their reader.
#pragma once

#include "locomotion/camera.hpp"

#include <string>

namespace locomotion
{

// The forms a camera file can take.
enum class CameraFileFormat {
  FileStorage, // OpenCV FileStorage YAML or JSON, full or simple form (Camera::parse_file_storage)
  TsaiXml,     // Tsai calibration XML as PETS 2009 gives it (parse_tsai_xml, fit_tsai_camera)
};

// The form of a camera file's text: Tsai XML when it holds <Camera>, <Geometry> and <Intrinsic>
// elements, else FileStorage (whose reader refuses any other XML).
CameraFileFormat camera_file_format(const std::string &text);

// Parses a camera file's text by its form; `source` names it in the std::runtime_error thrown
// for a malformed file (a Tsai camera that cannot be converted included).
Camera parse_camera_file(const std::string &text, const std::string &source);

// Reads and parses a camera file (what Camera::load does).
Camera load_camera_file(const std::string &path);

} // namespace locomotion
