// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_writer.hpp"

#include "locomotion/synth_frame.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

namespace fs = std::filesystem;

std::string numbered(const std::string &prefix, int i, const char *ext)
{
  char name[32];
  std::snprintf(name, sizeof name, "%06d", i);
  return prefix + name + ext;
}

void write_png(const std::string &path, const cv::Mat &image)
{
  if (!cv::imwrite(path, image))
    throw std::runtime_error(path + ": cannot write the PNG image");
}

} // namespace

RenderReport render_scene(const Scene &scene, const std::string &outdir,
                          const RenderOptions &options)
{
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec)
    throw std::runtime_error(outdir + ": cannot create the output folder: " + ec.message());
  const fs::path dir(outdir);
  RenderReport report;
  report.video = (dir / "video.avi").string();
  report.camera = (dir / "camera.yml").string();
  report.truth = (dir / "truth.jsonl").string();
  if (options.masks)
    fs::create_directories(dir / "masks");

  SceneRenderer renderer(scene);
  scene.camera.save(report.camera, "Camera of the generated scene " + scene.source +
                                       " (written by locomotion-scene).");
  cv::VideoWriter video(report.video, cv::CAP_OPENCV_MJPEG,
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), scene.fps,
                        scene.camera.image_size());
  if (!video.isOpened())
    throw std::runtime_error(report.video + ": OpenCV's MJPEG writer cannot open the file");
  video.set(cv::VIDEOWRITER_PROP_QUALITY, scene.degradations.jpeg_quality);
  std::ofstream truth(report.truth);
  if (!truth)
    throw std::runtime_error(report.truth + ": cannot write the ground truth");

  for (int i = 0; i < renderer.frame_count(); ++i) {
    RenderedFrame f = renderer.render(i);
    video.write(f.bgr);
    truth << truth_json_line(f.truth) << '\n';
    if (options.masks)
      write_png(numbered((dir / "masks").string() + "/", i, ".png"), f.labels);
    if (std::find(options.png_frames.begin(), options.png_frames.end(), i) !=
        options.png_frames.end())
      write_png(numbered((dir / "frame-").string(), i, ".png"), f.bgr);
  }
  video.release();
  truth.close();
  if (!truth)
    throw std::runtime_error(report.truth + ": writing the ground truth failed (disk full?)");
  report.frames = renderer.frame_count();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

} // namespace locomotion
