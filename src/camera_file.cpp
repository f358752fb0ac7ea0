// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/camera_file.hpp"

#include "locomotion/tsai.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

CameraFileFormat camera_file_format(const std::string &text)
{
  const bool tsai = text.find("<Camera") != std::string::npos &&
                    text.find("<Geometry") != std::string::npos &&
                    text.find("<Intrinsic") != std::string::npos;
  return tsai ? CameraFileFormat::TsaiXml : CameraFileFormat::FileStorage;
}

Camera parse_camera_file(const std::string &text, const std::string &source)
{
  switch (camera_file_format(text)) {
  case CameraFileFormat::TsaiXml: {
    const TsaiCamera tsai = parse_tsai_xml(text, source); // its errors name the source
    try {
      return fit_tsai_camera(tsai).camera;
    } catch (const std::exception &e) {
      throw std::runtime_error(source + ": cannot convert the Tsai camera: " + e.what());
    }
  }
  case CameraFileFormat::FileStorage:
    return Camera::parse_file_storage(text, source);
  }
  throw std::logic_error("parse_camera_file: invalid CameraFileFormat");
}

Camera load_camera_file(const std::string &path)
{
  if (std::filesystem::is_directory(path))
    throw std::runtime_error(path + ": is a folder, not a camera file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path + ": cannot open camera file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_camera_file(text.str(), path);
}

Camera Camera::load(const std::string &path)
{
  return load_camera_file(path);
}

} // namespace locomotion
