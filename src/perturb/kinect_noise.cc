#include "perturb/kinect_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;
using perturb_internal::PixelRect;

namespace {

constexpr double kMaxTheta = 80.0 * M_PI / 180.0;

double AngleFactor(double theta) {
  const double t = std::clamp(theta, 0.0, kMaxTheta);
  const double r = t / (M_PI / 2 - t);
  return r * r;
}

// Work buffers, reused per thread (a first-touched page costs ~10 us here, BUILD-NOTES.md).
struct Scratch {
  // Depth after the lateral shifts over the work region plus a one-pixel border: NaN where the
  // border lies outside the image (no discontinuity there), 0 where inside (no depth).
  std::vector<float> shifted;
  std::vector<uint8_t> edge;  // 1 where a sample is near a discontinuity
  std::vector<uint8_t> temp;
  std::vector<float> normals;
};

// In-place max filter of radius r (Chebyshev) over a w x h byte image.
void Dilate(std::vector<uint8_t>* image, std::vector<uint8_t>* temp, int w, int h, int r) {
  if (r <= 0) return;
  std::vector<uint8_t>& a = *image;
  std::vector<uint8_t>& b = *temp;
  b.assign(a.size(), 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* in = a.data() + static_cast<size_t>(y) * w;
    uint8_t* out = b.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      if (!in[x]) continue;
      const int lo = std::max(0, x - r), hi = std::min(w - 1, x + r);
      for (int i = lo; i <= hi; ++i) out[i] = 1;
    }
  }
  std::fill(a.begin(), a.end(), 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* in = b.data() + static_cast<size_t>(y) * w;
    const int lo = std::max(0, y - r), hi = std::min(h - 1, y + r);
    for (int yy = lo; yy <= hi; ++yy) {
      uint8_t* out = a.data() + static_cast<size_t>(yy) * w;
      for (int x = 0; x < w; ++x) out[x] |= in[x];
    }
  }
}

// Rounds to the nearest integer for |x| < 2^22 without a libm call (no SSE4.1 here).
inline int RoundToInt(float x) { return static_cast<int>(x + 16384.5f) - 16384; }

}  // namespace

double KinectNoise::AxialSigma(double z, double theta, bool angle_term) {
  const double dz = z - 0.4;
  double sigma = 0.0012 + 0.0019 * dz * dz;
  if (angle_term) sigma += 0.0001 / std::sqrt(z) * AngleFactor(theta);
  return sigma;
}

KinectNoise::KinectNoise(const Options& options) : PerturbationWithOptions(options) {
  for (int i = 0; i <= kAngleSteps + 1; ++i) {
    const double c = std::min(1.0, static_cast<double>(i) / kAngleSteps);
    angle_term_[i] = static_cast<float>(AngleFactor(std::acos(c)));
  }
}

void KinectNoise::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  const int width = view->width(), height = view->height();
  const PixelRect rect = perturb_internal::RectOf(*view);
  if (rect.empty()) {
    record->Set("axial_sigma_mm", 0);
    record->Set("dropout_fraction", 0);
    return;
  }
  const float s = static_cast<float>(options_.lateral_sigma_px);
  const int max_shift = s > 0 ? std::min(15, static_cast<int>(std::ceil(3 * s))) : 0;
  // Shifts reach at most max_shift pixels, so nothing outside this region can gain depth.
  const PixelRect work = perturb_internal::Expand(rect, max_shift, width, height);
  const int ww = work.x_end - work.x_begin, wh = work.y_end - work.y_begin;
  const int stride = ww + 2;  // the padded buffer's row length
  thread_local Scratch scratch;
  std::vector<float>& shifted = scratch.shifted;
  shifted.resize(static_cast<size_t>(stride) * (wh + 2));
  scratch.normals.resize(2 * static_cast<size_t>(ww));
  const float kOutside = std::numeric_limits<float>::quiet_NaN();
  {
    // The border: outside the image or just outside the work region (no depth there).
    const float top = work.y_begin == 0 ? kOutside : 0.0f;
    const float bottom = work.y_end == height ? kOutside : 0.0f;
    const float left = work.x_begin == 0 ? kOutside : 0.0f;
    const float right = work.x_end == width ? kOutside : 0.0f;
    std::fill_n(shifted.begin(), stride, top);
    std::fill_n(shifted.begin() + static_cast<size_t>(wh + 1) * stride, stride, bottom);
    for (int y = 1; y <= wh; ++y) {
      shifted[static_cast<size_t>(y) * stride] = left;
      shifted[static_cast<size_t>(y) * stride + ww + 1] = right;
    }
  }
  const auto at = [stride](int x, int y) {  // work-region coordinates
    return static_cast<size_t>(y + 1) * stride + (x + 1);
  };

  // 1. Lateral shifts, reading the unmodified view (pixels outside `rect` have depth 0).
  const float* depth_in = view->depth.data();
  for (int y = 0; y < wh; ++y) {
    float* out = shifted.data() + at(0, y);
    const int gy = y + work.y_begin;
    if (max_shift == 0) {
      std::copy_n(depth_in + static_cast<size_t>(gy) * width + work.x_begin, ww, out);
      continue;
    }
    perturb_internal::FillNormals(fast, scratch.normals.data(), scratch.normals.size());
    const float limit = max_shift + 0.49f;
    for (int x = 0; x < ww; ++x) {
      const int dx = RoundToInt(std::min(std::max(s * scratch.normals[2 * x], -limit), limit));
      const int dy = RoundToInt(std::min(std::max(s * scratch.normals[2 * x + 1], -limit), limit));
      const int sx = x + work.x_begin + dx, sy = gy + dy;
      out[x] = (sx >= rect.x_begin && sx < rect.x_end && sy >= rect.y_begin && sy < rect.y_end)
                   ? depth_in[static_cast<size_t>(sy) * width + sx]
                   : 0.0f;
    }
  }

  // 2. Samples next to a discontinuity: a 4-neighbour without depth or with a jump. NaN
  // neighbours (outside the image) compare false both ways and so are no discontinuity.
  const float threshold = static_cast<float>(options_.edge_threshold_m);
  const int edge_px = options_.edge_dropout_px;
  if (edge_px > 0) {
    scratch.edge.assign(static_cast<size_t>(ww) * wh, 0);
    for (int y = 0; y < wh; ++y) {
      const float* z = shifted.data() + at(0, y);
      uint8_t* edge = scratch.edge.data() + static_cast<size_t>(y) * ww;
      for (int x = 0; x < ww; ++x) {
        const float c = z[x];
        if (!(c > 0.0f)) continue;
        const float n[4] = {z[x - 1], z[x + 1], z[x - stride], z[x + stride]};
        bool jump = false;
        for (float d : n) jump = jump || d == 0.0f || std::fabs(d - c) > threshold;
        edge[x] = jump;
      }
    }
    Dilate(&scratch.edge, &scratch.temp, ww, wh, edge_px - 1);
  }

  // 3-5. Axial noise, quantisation and dropout, written back to the view.
  const bool quantise = options_.disparity_subpixel > 0;
  const double bf = options_.baseline_m * options_.ir_focal_px;
  const double steps = options_.disparity_subpixel;
  const uint64_t drop_below =
      static_cast<uint64_t>(options_.dropout_fraction * 9007199254740992.0);  // 2^53
  const bool angles = options_.angle_term && options_.axial_scale > 0;
  const Intrinsics& k = view->intrinsics;
  const float inv_fx = static_cast<float>(1 / k.fx), inv_fy = static_cast<float>(1 / k.fy);
  const float* angle_term = angle_term_;
  double sigma_sum = 0;
  size_t valid = 0, dropped = 0;
  for (int y = 0; y < wh; ++y) {
    perturb_internal::FillNormals(fast, scratch.normals.data(), static_cast<size_t>(ww));
    const float* z = shifted.data() + at(0, y);
    const uint8_t* edge = edge_px > 0 ? scratch.edge.data() + static_cast<size_t>(y) * ww : nullptr;
    float* out = view->depth.data() + static_cast<size_t>(y + work.y_begin) * width + work.x_begin;
    const float v = static_cast<float>(y + work.y_begin - k.cy);  // v - cy
    for (int x = 0; x < ww; ++x) {
      const float c = z[x];
      if (!(c > 0.0f)) {
        out[x] = 0.0f;
        continue;
      }
      ++valid;
      const bool lose_random = drop_below > 0 && (fast.Next() >> 11) < drop_below;
      if ((edge != nullptr && edge[x]) || lose_random) {
        out[x] = 0.0f;
        ++dropped;
        continue;
      }
      float factor = 0.0f;
      if (angles) {
        // Tangents from the neighbours on the same surface (central differences, else
        // one-sided), normal = tu x tv, cos(theta) = |n . p| / (|n| |p|).
        const auto same = [&](float d) { return d > 0.0f && std::fabs(d - c) <= threshold; };
        const float u = static_cast<float>(x + work.x_begin - k.cx);  // u - cx
        const float zr = z[x + 1], zl = z[x - 1], zd = z[x + stride], zu = z[x - stride];
        const bool r_ok = same(zr), l_ok = same(zl), d_ok = same(zd), u_ok = same(zu);
        if ((r_ok || l_ok) && (d_ok || u_ok)) {
          const float za = r_ok ? zr : c, ua = r_ok ? u + 1 : u;
          const float zb = l_ok ? zl : c, ub = l_ok ? u - 1 : u;
          const float tu[3] = {(ua * za - ub * zb) * inv_fx, v * (za - zb) * inv_fy, za - zb};
          const float zc = d_ok ? zd : c, vc = d_ok ? v + 1 : v;
          const float zo = u_ok ? zu : c, vo = u_ok ? v - 1 : v;
          const float tv[3] = {u * (zc - zo) * inv_fx, (vc * zc - vo * zo) * inv_fy, zc - zo};
          const float n[3] = {tu[1] * tv[2] - tu[2] * tv[1], tu[2] * tv[0] - tu[0] * tv[2],
                              tu[0] * tv[1] - tu[1] * tv[0]};
          const float p[3] = {u * c * inv_fx, v * c * inv_fy, c};
          const float np = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
          const float nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
          const float pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
          if (nn > 0.0f) {
            const float cos_theta = std::min(1.0f, std::fabs(np) / std::sqrt(nn * pp));
            const float f = cos_theta * kAngleSteps;
            const int i = static_cast<int>(f);
            factor = angle_term[i] + (f - i) * (angle_term[i + 1] - angle_term[i]);
          }
        }
      }
      const double dz = c - 0.4;
      const double sigma =
          options_.axial_scale * (0.0012 + 0.0019 * dz * dz + 0.0001 / std::sqrt(c) * factor);
      sigma_sum += sigma;
      double noisy = std::max(1e-3, c + sigma * scratch.normals[x]);
      if (quantise) {
        const double disparity = std::nearbyint(steps * bf / noisy) / steps;
        if (!(disparity > 0)) {
          out[x] = 0.0f;
          ++dropped;
          continue;
        }
        noisy = bf / disparity;
      }
      out[x] = static_cast<float>(noisy);
    }
  }
  perturb_internal::SetRect(perturb_internal::CoveredRect(*view, work), view);
  const size_t kept = valid - dropped;
  record->Set("axial_sigma_mm", kept > 0 ? 1e3 * sigma_sum / kept : 0.0);
  record->Set("dropout_fraction", valid > 0 ? static_cast<double>(dropped) / valid : 0.0);
}

}  // namespace evalrun
