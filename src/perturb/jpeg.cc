#include "perturb/jpeg.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perturb/view_utils.h"
#include "util/error.h"

namespace evalrun {

namespace {

// Pixels outside [x0, x1) x [y0, y1), black by the caller's choice of crop, become `colour`;
// returns the squared error that adds.
double FillOutside(const std::array<uint8_t, 3>& colour, int x0, int y0, int x1, int y1,
                   RenderedView* view) {
  const double per_pixel = static_cast<double>(colour[0]) * colour[0] +
                           static_cast<double>(colour[1]) * colour[1] +
                           static_cast<double>(colour[2]) * colour[2];
  if (per_pixel == 0) return 0;
  const int w = view->width(), h = view->height();
  size_t filled = 0;
  const auto fill = [&](int y, int from, int to) {
    for (int x = from; x < to; ++x)
      std::copy(colour.begin(), colour.end(),
                view->rgb.begin() + 3 * (static_cast<std::ptrdiff_t>(y) * w + x));
    filled += static_cast<size_t>(std::max(0, to - from));
  };
  for (int y = 0; y < h; ++y) {
    if (y < y0 || y >= y1 || x1 <= x0) {
      fill(y, 0, w);
    } else {
      fill(y, 0, x0);
      fill(y, x1, w);
    }
  }
  return per_pixel * static_cast<double>(filled);
}

// `bgr` coded and decoded at `quality`.
cv::Mat Roundtrip(const cv::Mat& bgr, int quality) {
  thread_local std::vector<uint8_t> encoded;
  EVALRUN_CHECK(cv::imencode(".jpg", bgr, encoded, {cv::IMWRITE_JPEG_QUALITY, quality}),
                "jpeg: OpenCV could not encode the colour image");
  cv::Mat decoded = cv::imdecode(encoded, cv::IMREAD_COLOR);
  EVALRUN_CHECK(decoded.rows == bgr.rows && decoded.cols == bgr.cols && decoded.type() == CV_8UC3,
                "jpeg: OpenCV decoded an image of another shape");
  return decoded;
}

}  // namespace

Jpeg::Jpeg(const Options& options) : PerturbationWithOptions(options) {
  const cv::Mat black = Roundtrip(cv::Mat::zeros(16, 16, CV_8UC3), options_.quality);
  const cv::Vec3b first = black.at<cv::Vec3b>(0, 0);
  for (int y = 0; y < black.rows; ++y)
    for (int x = 0; x < black.cols; ++x)
      if (black.at<cv::Vec3b>(y, x) != first) return;
  black_decoded_ = std::array<uint8_t, 3>{first[2], first[1], first[0]};  // BGR to RGB
}

void Jpeg::Apply(RenderedView* view, PerturbationRecord* record, Rng&) const {
  perturb_internal::CheckViewShape(*view, kType);
  const int w = view->width(), h = view->height();
  // JPEG codes 16 x 16 blocks (8 x 8 luma, 2 x 2-subsampled chroma) independently: a crop
  // aligned to that grid with a black 16 px border codes and decodes exactly as the whole image
  // does, and the black blocks beyond it decode to black_decoded_. A rendered view's background
  // is black: about 10x less work for an object of 150 x 150 px.
  const perturb_internal::PixelRect box = black_decoded_ ? perturb_internal::NonBlackRect(*view)
                                                         : perturb_internal::PixelRect{0, w, 0, h};
  if (box.empty() && black_decoded_ == std::array<uint8_t, 3>{0, 0, 0}) {
    record->Set("psnr_db", 99.0);
    return;
  }
  constexpr int kBlock = 16;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // an empty crop for a black image
  if (!box.empty()) {
    x0 = std::max(0, (box.x_begin - kBlock) / kBlock * kBlock);
    y0 = std::max(0, (box.y_begin - kBlock) / kBlock * kBlock);
    x1 = std::min(w, (box.x_end + 2 * kBlock - 1) / kBlock * kBlock);
    y1 = std::min(h, (box.y_end + 2 * kBlock - 1) / kBlock * kBlock);
  }
  double sum_sq = 0;
  if (black_decoded_) sum_sq = FillOutside(*black_decoded_, x0, y0, x1, y1, view);
  if (x1 > x0 && y1 > y0) sum_sq += CodeCrop(x0, y0, x1, y1, view);
  const double mse = sum_sq / static_cast<double>(view->rgb.size());
  record->Set("psnr_db", mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse));
}

double Jpeg::CodeCrop(int x0, int y0, int x1, int y1, RenderedView* view) const {
  const int w = view->width(), h = view->height();
  const cv::Mat rgb = cv::Mat(h, w, CV_8UC3, view->rgb.data())(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  // OpenCV's codec takes BGR: its luma/chroma split (and the chroma subsampling that follows)
  // weights the channels, so RGB must be swapped in and back out.
  thread_local cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  thread_local cv::Mat decoded;
  cv::cvtColor(Roundtrip(bgr, options_.quality), decoded, cv::COLOR_BGR2RGB);
  double sum_sq = 0;
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* out = decoded.ptr<uint8_t>(y);
    uint8_t* in = view->rgb.data() + 3 * (static_cast<size_t>(y0 + y) * w + x0);
    for (size_t i = 0; i < 3 * static_cast<size_t>(rgb.cols); ++i) {
      const double d = static_cast<double>(out[i]) - in[i];
      sum_sq += d * d;
      in[i] = out[i];
    }
  }
  return sum_sq;
}

}  // namespace evalrun
