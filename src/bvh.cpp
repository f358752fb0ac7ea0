// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/bvh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

// Nesting deeper than this is not a human skeleton; it guards against hostile files.
constexpr int kMaxDepth = 256;
// Offsets and channel values beyond this are corrupt (no unit makes a body this big).
constexpr double kMaxMagnitude = 1e7;

struct Token {
  std::string text;
  int line = 0;
};

// Splits the HIERARCHY part into whitespace tokens with line numbers; stops after "MOTION".
class Tokens
{
public:
  Tokens(const std::string &text, const std::string &source) : text_(text), source_(source) {}

  bool at_end()
  {
    skip_space();
    return pos_ >= text_.size();
  }

  Token next(const char *what)
  {
    skip_space();
    if (pos_ >= text_.size())
      fail(line_,
           std::string("unexpected end of file, expected ") + what + " (is the file truncated?)");
    size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])))
      ++pos_;
    return {text_.substr(start, pos_ - start), line_};
  }

  void expect(const char *word)
  {
    Token t = next(word);
    if (t.text != word)
      fail(t.line, std::string("expected '") + word + "' but found '" + t.text + "'");
  }

  double number(const char *what)
  {
    Token t = next(what);
    return parse_number(t.text, t.line, what);
  }

  // Everything after the current position, and the line it starts on.
  size_t position() const { return pos_; }
  int line() const { return line_; }

  [[noreturn]] void fail(int line, const std::string &msg) const
  {
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ": " + msg);
  }

  double parse_number(const std::string &s, int line, const char *what) const
  {
    char *end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0')
      fail(line, std::string("expected a number for ") + what + " but found '" + s + "'");
    if (!std::isfinite(v))
      fail(line, std::string("non-finite value '") + s + "' for " + what);
    if (std::abs(v) > kMaxMagnitude)
      fail(line,
           std::string("value ") + s + " for " + what + " is implausibly large (corrupt file?)");
    return v;
  }

private:
  void skip_space()
  {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n')
        ++line_;
      ++pos_;
    }
  }

  const std::string &text_;
  const std::string &source_;
  size_t pos_ = 0;
  int line_ = 1;
};

Channel parse_channel(const Tokens &tok, const Token &t)
{
  static const char *names[] = {"Xposition", "Yposition", "Zposition",
                                "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (t.text == names[i])
      return Channel(i);
  tok.fail(t.line, "unknown channel '" + t.text + "' (expected Xposition..Zrotation)");
}

Eigen::Vector3d axis_vector(Axis a)
{
  switch (a) {
  case Axis::PosX:
    return Eigen::Vector3d::UnitX();
  case Axis::NegX:
    return -Eigen::Vector3d::UnitX();
  case Axis::PosY:
    return Eigen::Vector3d::UnitY();
  case Axis::NegY:
    return -Eigen::Vector3d::UnitY();
  case Axis::PosZ:
    return Eigen::Vector3d::UnitZ();
  case Axis::NegZ:
    return -Eigen::Vector3d::UnitZ();
  }
  throw std::invalid_argument("invalid Axis value");
}

void parse_hierarchy(Tokens &tok, BvhClip &clip)
{
  tok.expect("HIERARCHY");
  Token root = tok.next("ROOT");
  if (root.text != "ROOT")
    tok.fail(root.line, "expected 'ROOT' after HIERARCHY but found '" + root.text + "'");
  // Iterative descent with an explicit stack, so deep nesting cannot overflow the C++ stack.
  std::vector<int> stack;
  Token keyword = root;
  while (true) {
    if (keyword.text == "ROOT" || keyword.text == "JOINT" || keyword.text == "End") {
      if (keyword.text == "ROOT" && !clip.joints.empty())
        tok.fail(keyword.line, "a second ROOT; only one skeleton per file is supported");
      if (keyword.text != "ROOT" && stack.empty())
        tok.fail(keyword.line, "'" + keyword.text + "' outside of the ROOT's braces");
      if (int(stack.size()) >= kMaxDepth)
        tok.fail(keyword.line, "hierarchy nested deeper than " + std::to_string(kMaxDepth) +
                                   " levels (corrupt file?)");
      BvhJoint j;
      j.parent = stack.empty() ? -1 : stack.back();
      if (keyword.text == "End") {
        tok.expect("Site");
        j.end_site = true;
        j.name = clip.joints[j.parent].name + "_End";
      } else {
        j.name = tok.next("a joint name").text;
      }
      tok.expect("{");
      tok.expect("OFFSET");
      for (int k = 0; k < 3; ++k)
        j.offset[k] = tok.number("OFFSET");
      if (!j.end_site) {
        Token c = tok.next("CHANNELS");
        if (c.text != "CHANNELS")
          tok.fail(c.line,
                   "expected 'CHANNELS' for joint '" + j.name + "' but found '" + c.text + "'");
        Token n = tok.next("channel count");
        double count = tok.parse_number(n.text, n.line, "CHANNELS count");
        if (count < 0 || count > 6 || count != std::floor(count))
          tok.fail(n.line, "channel count " + n.text + " of joint '" + j.name +
                               "' must be an integer from 0 to 6");
        j.first_channel = clip.channel_count;
        for (int k = 0; k < int(count); ++k) {
          Token ct = tok.next("a channel name");
          j.channels.push_back(parse_channel(tok, ct));
        }
        clip.channel_count += int(count);
      }
      clip.joints.push_back(j);
      stack.push_back(int(clip.joints.size()) - 1);
    } else if (keyword.text == "}") {
      if (stack.empty())
        tok.fail(keyword.line, "unbalanced '}'");
      stack.pop_back();
      if (stack.empty())
        break;
    } else {
      tok.fail(keyword.line, "unexpected '" + keyword.text + "' (expected JOINT, End Site or '}')");
    }
    keyword = tok.next(stack.empty() ? "ROOT" : "JOINT, End Site or '}'");
  }
}

void parse_motion(const std::string &text, Tokens &tok, BvhClip &clip)
{
  tok.expect("MOTION");
  tok.expect("Frames:");
  Token fn = tok.next("frame count");
  double frames = tok.parse_number(fn.text, fn.line, "Frames");
  if (frames < 1 || frames != std::floor(frames))
    tok.fail(fn.line, "Frames: must be a positive integer, found '" + fn.text + "'");
  tok.expect("Frame");
  tok.expect("Time:");
  Token ft = tok.next("frame time");
  clip.frame_time = tok.parse_number(ft.text, ft.line, "Frame Time");
  if (!(clip.frame_time > 1e-5 && clip.frame_time < 10.0))
    tok.fail(ft.line, "Frame Time " + ft.text + " s is not a plausible frame period");

  // Motion lines: one frame per non-empty line, exactly channel_count numbers each.
  std::istringstream in(text.substr(tok.position()));
  std::string line;
  int line_no = tok.line();
  bool first = true;
  const long expected = long(frames);
  while (std::getline(in, line)) {
    if (!first)
      ++line_no;
    first = false;
    std::istringstream ls(line);
    std::vector<double> values;
    values.reserve(size_t(clip.channel_count));
    std::string word;
    while (ls >> word) {
      if (int(values.size()) == clip.channel_count)
        tok.fail(line_no, "frame has more than the " + std::to_string(clip.channel_count) +
                              " values the hierarchy's CHANNELS declare");
      values.push_back(tok.parse_number(word, line_no, "a channel value"));
    }
    if (values.empty())
      continue;
    if (int(values.size()) != clip.channel_count)
      tok.fail(line_no, "frame has " + std::to_string(values.size()) + " values but the " +
                            "hierarchy's CHANNELS declare " + std::to_string(clip.channel_count) +
                            " (truncated line?)");
    if (long(clip.motion.size()) == expected)
      tok.fail(line_no, "more frames than 'Frames: " + fn.text + "' declares");
    clip.motion.push_back(std::move(values));
  }
  if (long(clip.motion.size()) != expected)
    tok.fail(line_no, "file ends after " + std::to_string(clip.motion.size()) +
                          " frames but 'Frames: " + fn.text + "' declares " + fn.text +
                          " (truncated file?)");
}

// Frames to look at when detecting the unit and up axis: a spread-out subset, for speed.
std::vector<int> sample_frames(const BvhClip &clip)
{
  std::vector<int> frames;
  int step = std::max(1, clip.frame_count() / 200);
  for (int i = 0; i < clip.frame_count(); i += step)
    frames.push_back(i);
  return frames;
}

std::string lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// Up axis of the file: head above feet if the names say which is which, else the axis of the
// body's largest extent, signed so the root is above the lowest joints.
Axis detect_up(const BvhClip &clip, const std::vector<std::vector<Eigen::Vector3d>> &poses)
{
  std::vector<int> heads, feet;
  for (int j = 0; j < int(clip.joints.size()); ++j) {
    std::string n = lower(clip.joints[j].name);
    if (clip.joints[j].end_site)
      continue;
    if (n.find("head") != std::string::npos)
      heads.push_back(j);
    else if (n.find("foot") != std::string::npos || n.find("toe") != std::string::npos ||
             n.find("ankle") != std::string::npos)
      feet.push_back(j);
  }
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  if (!heads.empty() && !feet.empty()) {
    for (const auto &p : poses) {
      Eigen::Vector3d h = Eigen::Vector3d::Zero(), f = Eigen::Vector3d::Zero();
      for (int j : heads)
        h += p[j];
      for (int j : feet)
        f += p[j];
      up += h / double(heads.size()) - f / double(feet.size());
    }
  } else {
    Eigen::Vector3d extent = Eigen::Vector3d::Zero();
    Eigen::Vector3d root_above = Eigen::Vector3d::Zero();
    for (const auto &p : poses) {
      Eigen::Vector3d lo = p[0], hi = p[0];
      for (const auto &q : p) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      extent += hi - lo;
      root_above += p[0] - (lo + hi) / 2.0;
    }
    int k;
    extent.maxCoeff(&k);
    up[k] = root_above[k] >= 0 ? 1.0 : -1.0;
  }
  int k;
  up.cwiseAbs().maxCoeff(&k);
  if (up.norm() == 0 || std::abs(up[k]) < 0.8 * up.norm())
    throw std::runtime_error(clip.source +
                             ": cannot tell the up axis from the poses (the body is not "
                             "upright along a file axis); set BvhReadOptions::up");
  static const Axis pos[] = {Axis::PosX, Axis::PosY, Axis::PosZ};
  static const Axis neg[] = {Axis::NegX, Axis::NegY, Axis::NegZ};
  return up[k] > 0 ? pos[k] : neg[k];
}

// Largest vertical extent of the posed body over the sampled frames, in file units.
double body_height_units(const std::vector<std::vector<Eigen::Vector3d>> &poses, Axis up)
{
  Eigen::Vector3d u = axis_vector(up);
  double best = 0.0;
  for (const auto &p : poses) {
    double lo = 1e300, hi = -1e300;
    for (const auto &q : p) {
      lo = std::min(lo, q.dot(u));
      hi = std::max(hi, q.dot(u));
    }
    best = std::max(best, hi - lo);
  }
  return best;
}

// Unit that makes the body's joint extent closest to a typical adult's (about 1.6 m; stature
// 1.5-2.0 m). Candidate units differ by factors of 2.2 or more, so the choice is clear-cut.
double detect_unit(const BvhClip &clip, double height_units)
{
  struct Unit {
    const char *name;
    double metres;
  };
  // CMU's length unit is 1/0.45 inch (its .asf files store inches times 0.45): 0.05644 m.
  static const Unit units[] = {
      {"metre", 1.0},       {"CMU unit (1/0.45 inch)", 2.54 / 100.0 / 0.45},
      {"decimetre", 0.1},   {"inch", 0.0254},
      {"centimetre", 0.01}, {"millimetre", 0.001}};
  double best = 0, best_err = 1e300;
  for (const auto &u : units) {
    double err = std::abs(std::log(height_units * u.metres / 1.6));
    if (err < best_err) {
      best_err = err;
      best = u.metres;
    }
  }
  double h = height_units * best;
  if (h < 1.1 || h > 2.4)
    throw std::runtime_error(clip.source + ": the skeleton is " + std::to_string(height_units) +
                             " file units tall, which matches no known unit for a person "
                             "(metre, CMU unit, inch, cm, mm); set "
                             "BvhReadOptions::metres_per_unit");
  return best;
}

// Positions in file units and axes (no unit or up-axis conversion).
std::vector<Eigen::Vector3d> file_positions(const BvhClip &clip, const BvhFrame &f)
{
  std::vector<Eigen::Vector3d> pos(clip.joints.size());
  std::vector<Eigen::Quaterniond> glob(clip.joints.size());
  for (size_t j = 0; j < clip.joints.size(); ++j) {
    int p = clip.joints[j].parent;
    if (p < 0) {
      glob[j] = f.rotation[j];
      pos[j] = f.translation[j];
    } else {
      glob[j] = glob[size_t(p)] * f.rotation[j];
      pos[j] = pos[size_t(p)] + glob[size_t(p)] * f.translation[j];
    }
  }
  return pos;
}

} // namespace

int BvhClip::find(const std::string &name) const
{
  for (int j = 0; j < int(joints.size()); ++j)
    if (joints[j].name == name)
      return j;
  return -1;
}

const char *axis_name(Axis a)
{
  static const char *names[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return names[int(a)];
}

Eigen::Quaterniond file_to_world(Axis up)
{
  Eigen::Vector3d u = axis_vector(up);
  // FromTwoVectors picks an arbitrary axis for opposite vectors; fix it for -Z so it is stable.
  if (up == Axis::NegZ)
    return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  return Eigen::Quaterniond::FromTwoVectors(u, Eigen::Vector3d::UnitZ());
}

BvhClip parse_bvh(const std::string &text, const BvhReadOptions &options, const std::string &source)
{
  BvhClip clip;
  clip.source = source;
  Tokens tok(text, source);
  if (tok.at_end())
    tok.fail(1, "empty file; expected 'HIERARCHY'");
  parse_hierarchy(tok, clip);
  if (tok.at_end())
    tok.fail(tok.line(), "no MOTION section after the hierarchy (truncated file?)");
  parse_motion(text, tok, clip);

  std::vector<std::vector<Eigen::Vector3d>> poses;
  for (int i : sample_frames(clip))
    poses.push_back(file_positions(clip, bvh_frame(clip, i)));
  clip.up = options.up ? *options.up : detect_up(clip, poses);
  double height_units = body_height_units(poses, clip.up);
  if (options.metres_per_unit) {
    if (!(*options.metres_per_unit > 0) || !std::isfinite(*options.metres_per_unit))
      throw std::invalid_argument("BvhReadOptions::metres_per_unit must be positive");
    clip.metres_per_unit = *options.metres_per_unit;
  } else {
    clip.metres_per_unit = detect_unit(clip, height_units);
  }
  clip.extent_m = height_units * clip.metres_per_unit;
  return clip;
}

BvhClip read_bvh(const std::string &path, const BvhReadOptions &options)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot open BVH file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_bvh(ss.str(), options, path);
}

BvhFrame bvh_frame(const BvhClip &clip, int frame)
{
  if (frame < 0 || frame >= clip.frame_count())
    throw std::out_of_range(clip.source + ": frame " + std::to_string(frame) +
                            " out of range [0, " + std::to_string(clip.frame_count()) + ")");
  const auto &values = clip.motion[size_t(frame)];
  BvhFrame f;
  f.rotation.resize(clip.joints.size(), Eigen::Quaterniond::Identity());
  f.translation.resize(clip.joints.size());
  for (size_t j = 0; j < clip.joints.size(); ++j) {
    const BvhJoint &joint = clip.joints[j];
    Eigen::Vector3d t = joint.offset;
    Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      double v = values[size_t(joint.first_channel) + c];
      int ch = int(joint.channels[c]);
      if (ch < 3) {
        // A position channel gives that coordinate of the joint in its parent (it replaces the
        // offset, which for roots is conventionally zero and for others equals the rest value).
        t[ch] = v;
      } else {
        // Rotations compose in the order listed: the first channel is the outermost.
        r = r * Eigen::AngleAxisd(v * M_PI / 180.0, Eigen::Vector3d::Unit(ch - 3));
      }
    }
    f.rotation[j] = r.normalized();
    f.translation[j] = t;
  }
  return f;
}

BvhFrame bvh_frame_at(const BvhClip &clip, double t)
{
  if (!std::isfinite(t))
    throw std::invalid_argument(clip.source + ": non-finite time");
  double x = std::clamp(t / clip.frame_time, 0.0, double(clip.frame_count() - 1));
  int i = std::min(int(std::floor(x)), clip.frame_count() - 1);
  double w = x - i;
  BvhFrame a = bvh_frame(clip, i);
  if (w <= 0.0 || i + 1 >= clip.frame_count())
    return a;
  BvhFrame b = bvh_frame(clip, i + 1);
  for (size_t j = 0; j < a.rotation.size(); ++j) {
    a.rotation[j] = a.rotation[j].slerp(w, b.rotation[j]);
    a.translation[j] = (1.0 - w) * a.translation[j] + w * b.translation[j];
  }
  return a;
}

std::vector<Eigen::Vector3d> world_positions(const BvhClip &clip, const BvhFrame &frame)
{
  std::vector<Eigen::Vector3d> pos = file_positions(clip, frame);
  Eigen::Quaterniond r = file_to_world(clip.up);
  for (auto &p : pos)
    p = r * (p * clip.metres_per_unit);
  return pos;
}

std::vector<Eigen::Vector3d> world_positions(const BvhClip &clip, int frame)
{
  return world_positions(clip, bvh_frame(clip, frame));
}

std::vector<Eigen::Vector3d> world_positions_at(const BvhClip &clip, double t)
{
  return world_positions(clip, bvh_frame_at(clip, t));
}

} // namespace locomotion
