// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/motion_template.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

constexpr int kTemplates = kCycleStates;
constexpr double kDegenerateLimbPx = 1e-9;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Points a template projects: the canonical joints, then each foot's heel and tip.
enum FootPoint { LHeel = kJointCount, LTip, RHeel, RTip, kPointCount };

// Which params member gives a limb's width at each end.
using Width = double TemplateParams::*;

struct LimbSpec {
  int a, b;
  Width width_a, width_b;
  bool leg;
};

constexpr int J(Joint j)
{
  return int(j);
}

// Legs first: they define the legs' box.
const LimbSpec kLimbs[] = {
    {J(Joint::LHip), J(Joint::LKnee), &TemplateParams::thigh_hip, &TemplateParams::thigh_knee,
     true},
    {J(Joint::RHip), J(Joint::RKnee), &TemplateParams::thigh_hip, &TemplateParams::thigh_knee,
     true},
    {J(Joint::LKnee), J(Joint::LAnkle), &TemplateParams::shank_knee, &TemplateParams::shank_ankle,
     true},
    {J(Joint::RKnee), J(Joint::RAnkle), &TemplateParams::shank_knee, &TemplateParams::shank_ankle,
     true},
    {LHeel, LTip, &TemplateParams::foot_heel, &TemplateParams::foot_tip, true},
    {RHeel, RTip, &TemplateParams::foot_heel, &TemplateParams::foot_tip, true},
    {J(Joint::LShoulder), J(Joint::LElbow), &TemplateParams::arm_shoulder,
     &TemplateParams::arm_elbow, false},
    {J(Joint::RShoulder), J(Joint::RElbow), &TemplateParams::arm_shoulder,
     &TemplateParams::arm_elbow, false},
    {J(Joint::LElbow), J(Joint::LWrist), &TemplateParams::forearm_elbow,
     &TemplateParams::forearm_wrist, false},
    {J(Joint::RElbow), J(Joint::RWrist), &TemplateParams::forearm_elbow,
     &TemplateParams::forearm_wrist, false},
    {J(Joint::Hips), J(Joint::Neck), &TemplateParams::torso_hips, &TemplateParams::torso_neck,
     false},
};
constexpr int kLimbCount = int(sizeof(kLimbs) / sizeof(kLimbs[0]));

Eigen::Vector2d eig(cv::Point2d p)
{
  return {p.x, p.y};
}

// flow_difference without the parameter check, for the per-sample loop (ε checked once). sqrt,
// not hypot: pixel flows cannot overflow, and hypot is several times slower.
// A sample's share of D (Paper and Bounded: a per-sample term of weight 1).
// share_normed takes the norms |v| and |m| as share computes them, so that the match loop takes
// them once per sample instead of once per sample, state and offset.
inline Share share_normed(double vx, double vy, double nv, double mx, double my, double nm,
                          TemplateDistance d, double eps)
{
  const double diff = std::sqrt((vx - mx) * (vx - mx) + (vy - my) * (vy - my));
  switch (d) {
  case TemplateDistance::Paper:
    return {eps * diff / (std::max(nv, eps) * std::max(nm, eps)), 1.0};
  case TemplateDistance::Bounded:
    return {diff / (nv + nm + eps), 1.0};
  case TemplateDistance::Ratio:
    break;
  }
  return {diff, nv + nm + eps};
}

inline double norm(double x, double y)
{
  return std::sqrt(x * x + y * y);
}

inline Share share(double vx, double vy, double mx, double my, TemplateDistance d, double eps)
{
  return share_normed(vx, vy, norm(vx, vy), mx, my, norm(mx, my), d, eps);
}

void check_placement(const TemplatePlacement &place)
{
  if (!(place.height > 0) || !std::isfinite(place.height))
    throw std::invalid_argument("MotionTemplates: placement height " +
                                std::to_string(place.height) +
                                " m must be a positive stature in metres");
  if (!place.ground.allFinite() || !place.velocity.allFinite() || !std::isfinite(place.heading))
    throw std::invalid_argument(
        "MotionTemplates: placement ground, velocity and heading must be finite numbers");
}

void check_state(int state)
{
  if (state < 0 || state >= kTemplates)
    throw std::invalid_argument("MotionTemplates: state " + std::to_string(state) +
                                " has no motion template; walk/run states are 0.." +
                                std::to_string(kTemplates - 1) + " (standing, 32, has none)");
}

// Running bounding box of points.
struct Bounds {
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  // Grows the box by the four corners of a trapezoid with ends a and b, half widths ha and hb.
  void add_trapezoid(const Eigen::Vector2d &a, const Eigen::Vector2d &b, double ha, double hb)
  {
    const Eigen::Vector2d u = (b - a).normalized(), normal(-u.y(), u.x());
    for (const Eigen::Vector2d &corner :
         {Eigen::Vector2d(a + ha * normal), Eigen::Vector2d(a - ha * normal),
          Eigen::Vector2d(b + hb * normal), Eigen::Vector2d(b - hb * normal)}) {
      lo_x = std::min(lo_x, corner.x());
      hi_x = std::max(hi_x, corner.x());
      lo_y = std::min(lo_y, corner.y());
      hi_y = std::max(hi_y, corner.y());
    }
  }
};

} // namespace

int TemplateMatch::best() const
{
  int best = -1;
  for (int s = 0; s < kTemplates; ++s)
    if (std::isfinite(distance[s]) && (best < 0 || distance[s] < distance[best]))
      best = s;
  return best;
}

Eigen::Affine2d limb_transform(cv::Point2d a0, cv::Point2d b0, cv::Point2d a1, cv::Point2d b1)
{
  const Eigen::Vector2d A0 = eig(a0), A1 = eig(a1);
  const Eigen::Vector2d e0 = eig(b0) - A0, e1 = eig(b1) - A1;
  const double l0 = e0.norm(), l1 = e1.norm();
  Eigen::Affine2d t(Eigen::Translation2d(A1 - A0));
  if (l0 < kDegenerateLimbPx || l1 < kDegenerateLimbPx)
    return t;
  // atan2 of cross and dot: the paper's cosine-rule angle with its sign.
  const double theta = std::atan2(e0.x() * e1.y() - e0.y() * e1.x(), e0.dot(e1));
  const Eigen::Vector2d u = e1 / l1;
  Eigen::Affine2d stretch = Eigen::Affine2d::Identity();
  stretch.linear() += (l1 / l0 - 1.0) * u * u.transpose();
  t = Eigen::Translation2d(A1) * stretch * Eigen::Rotation2Dd(theta) * Eigen::Translation2d(-A0);
  return t;
}

cv::Point2d limb_motion(cv::Point2d a0, cv::Point2d b0, cv::Point2d a1, cv::Point2d b1,
                        cv::Point2d p1)
{
  const Eigen::Vector2d p = eig(p1);
  const Eigen::Vector2d p0 = limb_transform(a0, b0, a1, b1).inverse(Eigen::Affine) * p;
  return {p.x() - p0.x(), p.y() - p0.y()};
}

double flow_difference(cv::Point2d v, cv::Point2d m, const TemplateParams &params)
{
  if (!(params.min_flow_px > 0) || !std::isfinite(params.min_flow_px))
    throw std::invalid_argument("flow_difference: min_flow_px (ε) must be a positive number of "
                                "pixels per frame, got " +
                                std::to_string(params.min_flow_px));
  const Share sh = share(v.x, v.y, m.x, m.y, params.distance, params.min_flow_px);
  return sh.num / sh.den;
}

Pose place_pose(const Pose &body, const Eigen::Vector2d &ground, double heading)
{
  const Eigen::Rotation2Dd turn(heading);
  Pose world;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d &b = body.joints[size_t(j)];
    const Eigen::Vector2d xy = turn * b.head<2>() + ground;
    world.joints[size_t(j)] = Eigen::Vector3d(xy.x(), xy.y(), b.z());
  }
  return world;
}

MotionTemplates::MotionTemplates(const LocomotionModel &model, double fps,
                                 const TemplateParams &params)
    : fps_(fps), params_(params)
{
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument("MotionTemplates: fps " + std::to_string(fps) +
                                " must be the stream's positive frame rate");
  if (!(params.min_flow_px > 0) || !std::isfinite(params.min_flow_px))
    throw std::invalid_argument("MotionTemplates: min_flow_px (ε) must be a positive number of "
                                "pixels per frame, got " +
                                std::to_string(params.min_flow_px));
  for (const LimbSpec &limb : kLimbs)
    if (!(params.*limb.width_a > 0) || !(params.*limb.width_b > 0))
      throw std::invalid_argument(
          "MotionTemplates: limb widths must be positive fractions of stature");
  if (!(params.foot_back >= 0) || !(params.foot_front >= 0))
    throw std::invalid_argument("MotionTemplates: foot_back and foot_front must be >= 0");
  if (!(params.align_search_px >= 0) || !std::isfinite(params.align_search_px))
    throw std::invalid_argument("MotionTemplates: align_search_px must be 0 or more pixels, got " +
                                std::to_string(params.align_search_px));
  for (const ModeInfo &m : kModes)
    if (m.cyclic() && !(model.cycle_duration(m.mode) > 0))
      throw std::invalid_argument(std::string("MotionTemplates: the model's ") + m.name +
                                  " cycle duration is not positive; rebuild the model with " +
                                  m.name + " clips");
  for (int s = 0; s < kTemplates; ++s) {
    const Mode m = mode_of(s);
    const double phi = (phase_of(s) + 0.5) / mode_info(m).phases;
    poses_[s][0] = model.pose(m, phi, 1.0);
    poses_[s][1] = model.pose(m, phi - 1.0 / (model.cycle_duration(m) * fps), 1.0);
    limbs_[s].resize(kLimbCount);
  }
  match_.distance.fill(kNaN);
  match_.counted.fill(0);
}

Eigen::Vector2d MotionTemplates::feet_shift(const Camera &camera,
                                            const TemplatePlacement &place) const
{
  if (!std::isfinite(place.foot_px.x) || !std::isfinite(place.foot_px.y))
    return Eigen::Vector2d::Zero();
  const cv::Point2d model_foot =
      camera.project(Eigen::Vector3d(place.ground.x(), place.ground.y(), 0));
  if (!std::isfinite(model_foot.x) || !std::isfinite(model_foot.y))
    return Eigen::Vector2d::Zero(); // behind the camera: nothing of it will be drawn anyway
  return eig(place.foot_px - model_foot);
}

void MotionTemplates::project_state(const Camera &camera, const TemplatePlacement &place, int state,
                                    const Eigen::Vector2d &shift)
{
  const double h = place.height;
  const double fx = camera.camera_matrix()(0, 0);
  const Eigen::RowVector3d depth_row = camera.rotation().row(2);
  const double depth_offset = camera.tvec()[2];
  // Image position and depth of every point, at t (0) and t − 1 (1).
  std::array<std::array<Eigen::Vector2d, kPointCount>, 2> px;
  std::array<double, kPointCount> depth{};
  for (int k = 0; k < 2; ++k) {
    Pose body = poses_[state][size_t(k)];
    for (Eigen::Vector3d &j : body.joints)
      j *= h;
    const Eigen::Vector2d ground = place.ground - double(k) * place.velocity / fps_;
    const Pose world = place_pose(body, ground, place.heading);
    std::array<Eigen::Vector3d, kPointCount> pts;
    std::copy(world.joints.begin(), world.joints.end(), pts.begin());
    for (auto [ankle, toe, heel, tip] :
         {std::array<int, 4>{J(Joint::LAnkle), J(Joint::LToe), LHeel, LTip},
          std::array<int, 4>{J(Joint::RAnkle), J(Joint::RToe), RHeel, RTip}}) {
      const Eigen::Vector3d foot = pts[size_t(toe)] - pts[size_t(ankle)];
      pts[size_t(heel)] = pts[size_t(ankle)] - params_.foot_back * foot;
      pts[size_t(tip)] = pts[size_t(toe)] + params_.foot_front * foot;
    }
    for (int i = 0; i < kPointCount; ++i) {
      px[size_t(k)][size_t(i)] = eig(camera.project(pts[size_t(i)])) + shift;
      if (k == 0)
        depth[size_t(i)] = depth_row.dot(pts[size_t(i)]) + depth_offset;
    }
  }
  std::vector<ImageLimb> &limbs = limbs_[state];
  for (int l = 0; l < kLimbCount; ++l) {
    const LimbSpec &spec = kLimbs[l];
    ImageLimb &limb = limbs[size_t(l)];
    const Eigen::Vector2d &a1 = px[0][size_t(spec.a)], &b1 = px[0][size_t(spec.b)];
    const Eigen::Vector2d &a0 = px[1][size_t(spec.a)], &b0 = px[1][size_t(spec.b)];
    limb.a = a1;
    limb.b = b1;
    limb.leg = spec.leg;
    limb.depth_a = depth[size_t(spec.a)];
    limb.depth_b = depth[size_t(spec.b)];
    limb.usable = a1.allFinite() && b1.allFinite() && a0.allFinite() && b0.allFinite() &&
                  limb.depth_a > 0 && limb.depth_b > 0 && (b1 - a1).norm() >= kDegenerateLimbPx;
    if (!limb.usable)
      continue;
    // Pinhole image width at each end's depth; lens distortion changes it by far less than the
    // widths' own uncertainty.
    limb.half_a = 0.5 * fx * params_.*spec.width_a * h / limb.depth_a;
    limb.half_b = 0.5 * fx * params_.*spec.width_b * h / limb.depth_b;
    const Eigen::Affine2d inv =
        limb_transform({a0.x(), a0.y()}, {b0.x(), b0.y()}, {a1.x(), a1.y()}, {b1.x(), b1.y()})
            .inverse(Eigen::Affine);
    limb.inv_linear = inv.linear();
    limb.inv_offset = inv.translation();
  }
}

void MotionTemplates::reserve(size_t n)
{
  // Grown only, so a stream stops allocating once its largest person has been seen.
  if (depth_.size() >= n)
    return;
  depth_.resize(n);
  flow_.resize(n);
  covered_.resize(n);
  seen_.resize(n);
  seen_alone_.resize(n);
  seen_valid_.resize(n);
  seen_norm_.resize(n);
  touched_.reserve(n);
  touched_at_.resize(n);
  model_norm_.resize(n);
  model_alone_.resize(n);
}

void MotionTemplates::rasterise(int state, int x0, int y0, int step, int cols, int rows)
{
  const size_t n = size_t(cols) * size_t(rows);
  std::fill_n(depth_.begin(), n, std::numeric_limits<float>::infinity());
  std::fill_n(covered_.begin(), n, std::uint8_t(0));
  touched_.clear();
  for (const ImageLimb &limb : limbs_[state]) {
    if (!limb.usable)
      continue;
    const Eigen::Vector2d axis = limb.b - limb.a;
    const double length = axis.norm();
    const Eigen::Vector2d u = axis / length, normal(-u.y(), u.x());
    // Grid range of the trapezoid's bounding box.
    Bounds bounds;
    bounds.add_trapezoid(limb.a, limb.b, limb.half_a, limb.half_b);
    const double lo_x = bounds.lo_x, hi_x = bounds.hi_x, lo_y = bounds.lo_y, hi_y = bounds.hi_y;
    const int c0 = std::max(0, int(std::ceil((lo_x - x0) / step)));
    const int c1 = std::min(cols - 1, int(std::floor((hi_x - x0) / step)));
    const int r0 = std::max(0, int(std::ceil((lo_y - y0) / step)));
    const int r1 = std::min(rows - 1, int(std::floor((hi_y - y0) / step)));
    const Eigen::Matrix2d motion_linear = Eigen::Matrix2d::Identity() - limb.inv_linear;
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const Eigen::Vector2d p(x0 + c * step, y0 + r * step);
        const Eigen::Vector2d d = p - limb.a;
        const double along = d.dot(u) / length;
        if (along < 0 || along > 1)
          continue;
        if (std::abs(d.dot(normal)) > limb.half_a + along * (limb.half_b - limb.half_a))
          continue;
        const size_t i = size_t(r) * size_t(cols) + size_t(c);
        const float z = float(limb.depth_a + along * (limb.depth_b - limb.depth_a));
        if (!(z < depth_[i]))
          continue;
        depth_[i] = z;
        // ΔP = P − T⁻¹(P), linear in P.
        const Eigen::Vector2d m = motion_linear * p - limb.inv_offset;
        flow_[i] = cv::Point2f(float(m.x()), float(m.y()));
        if (!covered_[i])
          touched_.push_back(int(i));
        covered_[i] = 1;
      }
    }
  }
}

const TemplateMatch &MotionTemplates::match(const Camera &camera, const TemplatePlacement &place,
                                            const FlowField &observed)
{
  check_placement(place);
  const size_t field_size = size_t(std::max(0, observed.cols)) * size_t(std::max(0, observed.rows));
  if (observed.step < 1 || observed.cols < 0 || observed.rows < 0 ||
      observed.vectors.size() != field_size || observed.valid.size() != field_size)
    throw std::invalid_argument(
        "MotionTemplates::match: observed flow field is malformed (step must be >= 1 and "
        "vectors/valid must hold cols × rows samples)");
  const Eigen::Vector2d shift = feet_shift(camera, place);
  for (int s = 0; s < kTemplates; ++s)
    project_state(camera, place, s, shift);

  // The legs' box: union over the templates of the leg trapezoids' bounding boxes at t.
  Bounds legs;
  for (const std::vector<ImageLimb> &limbs : limbs_)
    for (const ImageLimb &limb : limbs)
      if (limb.leg && limb.usable)
        legs.add_trapezoid(limb.a, limb.b, limb.half_a, limb.half_b);
  const double lo_x = legs.lo_x, hi_x = legs.hi_x, lo_y = legs.lo_y, hi_y = legs.hi_y;
  cv::Rect box;
  if (lo_x <= hi_x && lo_y <= hi_y) {
    const cv::Size image = camera.image_size();
    // Clamped before the int conversion so a far-off limb cannot overflow it.
    auto clamp = [](double v, int hi) { return int(std::clamp(v, -1.0, double(hi) + 1.0)); };
    const int x0 = clamp(std::floor(lo_x), image.width), x1 = clamp(std::ceil(hi_x), image.width);
    const int y0 = clamp(std::floor(lo_y), image.height);
    const int y1 = clamp(std::ceil(hi_y), image.height);
    box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & cv::Rect(cv::Point(0, 0), image);
  }
  match_.legs_box = box;
  match_.silhouette.fill(kNaN);
  match_.silhouette_samples = 0;
  match_.silhouette_offset = cv::Point(0, 0);

  // Ω: the observed grid samples inside the box.
  const cv::Rect &region = observed.region;
  const int step = observed.step;
  int c0 = 0, c1 = -1, r0 = 0, r1 = -1;
  if (!box.empty() && observed.cols > 0 && observed.rows > 0) {
    auto first = [&](int lo, int origin) { return std::max(0, (lo - origin + step - 1) / step); };
    c0 = box.x >= region.x ? first(box.x, region.x) : 0;
    r0 = box.y >= region.y ? first(box.y, region.y) : 0;
    const int last_x = box.x + box.width - 1 - region.x, last_y = box.y + box.height - 1 - region.y;
    c1 = last_x < 0 ? -1 : std::min(observed.cols - 1, last_x / step);
    r1 = last_y < 0 ? -1 : std::min(observed.rows - 1, last_y / step);
  }
  const int cols = std::max(0, c1 - c0 + 1), rows = std::max(0, r1 - r0 + 1);
  const size_t n = size_t(cols) * size_t(rows);
  match_.samples = int(n);

  // Alignment offsets (grid samples) searched along the image direction of the heading: a
  // tracker's ground position lags or leads the body along its path far more than across it.
  const int reach = int(std::ceil(params_.align_search_px / step));
  offsets_.clear();
  offsets_.push_back(cv::Point(0, 0));
  if (reach > 0 && n > 0) {
    const Eigen::Vector3d g(place.ground.x(), place.ground.y(), 0.0);
    const Eigen::Vector3d ahead =
        g + 0.1 * Eigen::Vector3d(std::cos(place.heading), std::sin(place.heading), 0.0);
    Eigen::Vector2d dir = eig(camera.project(ahead)) - eig(camera.project(g));
    if (dir.allFinite() && dir.norm() > 1e-9) {
      dir /= std::max(std::abs(dir.x()), std::abs(dir.y())); // one grid step per k
      for (int k = 1; k <= reach; ++k)
        for (int sign : {1, -1}) {
          const cv::Point o(int(std::lround(sign * k * dir.x())),
                            int(std::lround(sign * k * dir.y())));
          if (std::find(offsets_.begin(), offsets_.end(), o) == offsets_.end())
            offsets_.push_back(o);
        }
    }
  }
  // The observed side once, on Ω widened by the reach: v (zero where invalid) and its term
  // against no motion; and per offset the sums every template starts from, as if no limb covered
  // any sample, so that a template then only corrects the samples its limbs cover.
  const int pad = reach;
  const int wcols = cols + 2 * pad, wrows = rows + 2 * pad;
  reserve(std::max(n, size_t(wcols) * size_t(wrows)));
  const TemplateDistance kind = params_.distance;
  const double eps = params_.min_flow_px;
  for (int r = 0; r < wrows; ++r)
    for (int c = 0; c < wcols; ++c) {
      const size_t i = size_t(r) * size_t(wcols) + size_t(c);
      const int fr = r0 + r - pad, fc = c0 + c - pad;
      const bool inside = fr >= 0 && fc >= 0 && fr < observed.rows && fc < observed.cols;
      const size_t k = inside ? size_t(fr) * size_t(observed.cols) + size_t(fc) : 0;
      const bool valid = inside && observed.valid[k] != 0;
      seen_valid_[i] = valid;
      seen_[i] = valid ? observed.vectors[k] : cv::Point2f(0, 0);
      seen_norm_[i] = norm(seen_[i].x, seen_[i].y);
      seen_alone_[i] = valid ? share(seen_[i].x, seen_[i].y, 0, 0, kind, eps) : Share{};
    }
  const size_t n_off = offsets_.size();
  base_sum_.assign(n_off, 0.0);
  base_weight_.assign(n_off, 0.0);
  base_count_.assign(n_off, 0);
  for (size_t o = 0; o < n_off; ++o)
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const size_t i =
            size_t(r + pad + offsets_[o].y) * size_t(wcols) + size_t(c + pad + offsets_[o].x);
        base_sum_[o] += seen_alone_[i].num;
        base_weight_[o] += seen_alone_[i].den;
        base_count_[o] += seen_valid_[i];
      }
  distances_.assign(n_off * kTemplates, kNaN);
  counts_.assign(n_off * kTemplates, 0);
  for (int s = 0; s < kTemplates; ++s) {
    rasterise(s, region.x + c0 * step, region.y + r0 * step, step, cols, rows);
    // Per covered sample, what does not depend on the offset: its place in the widened grid,
    // |m|, and its share against no observed motion.
    const size_t n_touched = touched_.size();
    for (size_t j = 0; j < n_touched; ++j) {
      const int t = touched_[j];
      const int r = t / cols, c = t % cols;
      touched_at_[j] = (r + pad) * wcols + (c + pad);
      const cv::Point2f m = flow_[size_t(t)];
      model_norm_[j] = norm(m.x, m.y);
      model_alone_[j] = share_normed(0, 0, 0.0, m.x, m.y, model_norm_[j], kind, eps);
    }
    for (size_t o = 0; o < n_off; ++o) {
      double sum = base_sum_[o], weight = base_weight_[o];
      int counted = base_count_[o];
      const int shift = offsets_[o].y * wcols + offsets_[o].x;
      for (size_t j = 0; j < n_touched; ++j) {
        const size_t i = size_t(touched_at_[j] + shift);
        if (seen_valid_[i]) {
          const cv::Point2f v = seen_[i], m = flow_[size_t(touched_[j])];
          const Share both =
              share_normed(v.x, v.y, seen_norm_[i], m.x, m.y, model_norm_[j], kind, eps);
          sum += both.num - seen_alone_[i].num;
          weight += both.den - seen_alone_[i].den;
        } else {
          sum += model_alone_[j].num;
          weight += model_alone_[j].den;
          counted += 1;
        }
      }
      counts_[o * kTemplates + size_t(s)] = counted;
      distances_[o * kTemplates + size_t(s)] = weight > 0 ? sum / weight : kNaN;
    }
  }
  // The feet are aligned where the best template fits best (the first offset, none, wins ties).
  size_t best_o = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < n_off; ++o)
    for (int s = 0; s < kTemplates; ++s) {
      const double d = distances_[o * kTemplates + size_t(s)];
      if (d < best_d) {
        best_d = d;
        best_o = o;
      }
    }
  match_.valid_samples = base_count_[best_o];
  match_.still_distance =
      base_weight_[best_o] > 0 ? base_sum_[best_o] / base_weight_[best_o] : kNaN;
  match_.offset = cv::Point(offsets_[best_o].x * step, offsets_[best_o].y * step);
  for (int s = 0; s < kTemplates; ++s) {
    match_.distance[size_t(s)] = distances_[best_o * kTemplates + size_t(s)];
    match_.counted[size_t(s)] = counts_[best_o * kTemplates + size_t(s)];
  }
  return match_;
}

const TemplateMatch &MotionTemplates::match_silhouette(const ForegroundMask &fg)
{
  if (fg.mask.type() != CV_8UC1)
    throw std::invalid_argument("MotionTemplates::match_silhouette: the mask must be CV_8UC1");
  match_.silhouette.fill(kNaN);
  match_.silhouette_samples = 0;
  match_.silhouette_offset = cv::Point(0, 0);
  const cv::Rect box = match_.legs_box;
  if (box.empty() || fg.mask.empty())
    return match_;
  // A grid of at most about kSilhouetteSamples over the box: a 25 px person is sampled at every
  // pixel, a 400 px one every few pixels, for the same cost per track.
  constexpr double kSilhouetteSamples = 1600;
  const int step = std::max(1, int(std::ceil(std::sqrt(double(box.area()) / kSilhouetteSamples))));
  const int cols = (box.width + step - 1) / step, rows = (box.height + step - 1) / step;
  const size_t n = size_t(cols) * size_t(rows);
  const int reach = int(std::ceil(params_.align_search_px / step));
  // The shift is searched both ways, not only along the heading as for the flow: for someone
  // walking along the line of sight the heading is up and down the image, and the tracker's
  // ground error across it moves the whole silhouette sideways by pixels where the legs are a
  // few pixels apart (bench/tuning/toward_away_tune, the scene's true masks and the tracker's
  // placements, 0.28 m off on average: the best template's phase within ±2 of the truth on 47 %
  // of walking frames searching along the heading, 76 % searching both ways; 94 % at the true
  // placement).
  offsets_.clear();
  offsets_.push_back(cv::Point(0, 0));
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx)
      if (dx != 0 || dy != 0)
        offsets_.push_back(cv::Point(dx, dy));
  const int pad = reach;
  const int wcols = cols + 2 * pad, wrows = rows + 2 * pad;
  const size_t wn = size_t(wcols) * size_t(wrows);
  reserve(std::max(n, wn));
  if (fg_.size() < wn)
    fg_.resize(wn);
  // The foreground on the widened grid (outside the mask: background).
  const int mw = fg.mask.cols, mh = fg.mask.rows;
  for (int r = 0; r < wrows; ++r) {
    const int y = box.y + (r - pad) * step;
    const int my = int(std::floor(y * fg.scale_y));
    const std::uint8_t *row = my >= 0 && my < mh ? fg.mask.ptr<std::uint8_t>(my) : nullptr;
    for (int c = 0; c < wcols; ++c) {
      const int mx = int(std::floor((box.x + (c - pad) * step) * fg.scale_x));
      fg_[size_t(r) * size_t(wcols) + size_t(c)] =
          row && mx >= 0 && mx < mw && row[mx] == 255 ? 1 : 0;
    }
  }
  const size_t n_off = offsets_.size();
  fg_count_.assign(n_off, 0);
  for (size_t o = 0; o < n_off; ++o)
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        fg_count_[o] +=
            fg_[size_t(r + pad + offsets_[o].y) * size_t(wcols) + size_t(c + pad + offsets_[o].x)];
  sil_.assign(n_off * kTemplates, kNaN);
  for (int s = 0; s < kTemplates; ++s) {
    rasterise(s, box.x, box.y, step, cols, rows);
    const size_t n_touched = touched_.size();
    for (size_t j = 0; j < n_touched; ++j) {
      const int t = touched_[j];
      touched_at_[j] = (t / cols + pad) * wcols + (t % cols + pad);
    }
    for (size_t o = 0; o < n_off; ++o) {
      const int shift = offsets_[o].y * wcols + offsets_[o].x;
      int both = 0;
      for (size_t j = 0; j < n_touched; ++j)
        both += fg_[size_t(touched_at_[j] + shift)];
      const double total = double(n_touched) + double(fg_count_[o]);
      // 1 − Dice: 0 where template and foreground coincide, 1 where they do not meet.
      sil_[o * kTemplates + size_t(s)] = total > 0 ? 1.0 - 2.0 * both / total : kNaN;
    }
  }
  size_t best_o = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < n_off; ++o)
    for (int s = 0; s < kTemplates; ++s)
      if (sil_[o * kTemplates + size_t(s)] < best_d) {
        best_d = sil_[o * kTemplates + size_t(s)];
        best_o = o;
      }
  for (int s = 0; s < kTemplates; ++s)
    match_.silhouette[size_t(s)] = sil_[best_o * kTemplates + size_t(s)];
  match_.silhouette_samples = int(n);
  match_.silhouette_offset = cv::Point(offsets_[best_o].x * step, offsets_[best_o].y * step);
  return match_;
}

void MotionTemplates::render_silhouette(const Camera &camera, const TemplatePlacement &place,
                                        int state, const cv::Rect &region, cv::Mat &out)
{
  check_state(state);
  check_placement(place);
  project_state(camera, place, state, feet_shift(camera, place));
  out.create(std::max(0, region.height), std::max(0, region.width), CV_8UC1);
  const size_t n = size_t(out.rows) * size_t(out.cols);
  reserve(n);
  rasterise(state, region.x, region.y, 1, out.cols, out.rows);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c)
      out.at<std::uint8_t>(r, c) = covered_[size_t(r) * size_t(out.cols) + size_t(c)] ? 255 : 0;
}

void MotionTemplates::render(const Camera &camera, const TemplatePlacement &place, int state,
                             const cv::Rect &region, int step, FlowField &out)
{
  check_state(state);
  check_placement(place);
  if (step < 1)
    throw std::invalid_argument("MotionTemplates::render: grid step " + std::to_string(step) +
                                " must be at least 1 pixel");
  project_state(camera, place, state, feet_shift(camera, place));
  out.region = region;
  out.step = step;
  out.cols = region.width > 0 ? (region.width + step - 1) / step : 0;
  out.rows = region.height > 0 ? (region.height + step - 1) / step : 0;
  const size_t n = size_t(out.cols) * size_t(out.rows);
  reserve(n);
  rasterise(state, region.x, region.y, step, out.cols, out.rows);
  out.vectors.assign(flow_.begin(), flow_.begin() + std::ptrdiff_t(n));
  out.valid.assign(covered_.begin(), covered_.begin() + std::ptrdiff_t(n));
  for (size_t i = 0; i < n; ++i)
    if (!out.valid[i])
      out.vectors[i] = cv::Point2f(0, 0);
}

} // namespace locomotion
