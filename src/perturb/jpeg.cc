#include "perturb/jpeg.h"

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perturb/view_utils.h"
#include "util/error.h"

namespace evalrun {

void Jpeg::Apply(RenderedView* view, PerturbationRecord* record, Rng&) const {
  perturb_internal::CheckViewShape(*view, kType);
  const int w = view->width(), h = view->height();
  // OpenCV's codec takes BGR: its luma/chroma split (and the chroma subsampling that follows)
  // weights the channels, so RGB must be swapped in and back out.
  const cv::Mat rgb(h, w, CV_8UC3, view->rgb.data());
  thread_local cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  thread_local std::vector<uint8_t> encoded;
  EVALRUN_CHECK(cv::imencode(".jpg", bgr, encoded, {cv::IMWRITE_JPEG_QUALITY, options_.quality}),
                "jpeg: OpenCV could not encode the colour image");
  const cv::Mat decoded_bgr = cv::imdecode(encoded, cv::IMREAD_COLOR);
  EVALRUN_CHECK(decoded_bgr.rows == h && decoded_bgr.cols == w && decoded_bgr.type() == CV_8UC3,
                "jpeg: OpenCV decoded an image of another shape");
  thread_local cv::Mat decoded;
  cv::cvtColor(decoded_bgr, decoded, cv::COLOR_BGR2RGB);
  double sum_sq = 0;
  const uint8_t* out = decoded.ptr<uint8_t>(0);
  for (size_t i = 0; i < view->rgb.size(); ++i) {
    const double d = static_cast<double>(out[i]) - view->rgb[i];
    sum_sq += d * d;
    view->rgb[i] = out[i];
  }
  const double mse = sum_sq / static_cast<double>(view->rgb.size());
  record->Set("psnr_db", mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse));
}

}  // namespace evalrun
