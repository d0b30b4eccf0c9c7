#include <libimagequant.h>
#if defined(EASEL_PEERS_OPENMP)
#include <omp.h>
#endif

#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "easel/peers/colour_peers.hpp"

namespace easel::peers {

QuantizedImage libimagequant_quantize(const cv::Mat& bgr, int k, int speed) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("libimagequant_quantize: needs 8-bit BGR");
  }
  if (k < 2 || k > 256) throw std::invalid_argument("libimagequant_quantize: k must be in 2..256");
    // One thread, as the evaluation's protocol says: libimagequant parallelises with OpenMP, whose
    // OMP_NUM_THREADS is read when libgomp loads (a setenv in main is too late), and a thread-CPU
    // clock would then miss the other threads' work. This thread's parallel regions get one thread.
#if defined(EASEL_PEERS_OPENMP)
  omp_set_num_threads(1);
#endif
  std::unique_ptr<liq_attr, void (*)(liq_attr*)> attr(liq_attr_create(), liq_attr_destroy);
  if (!attr) throw std::runtime_error("libimagequant: cannot create attributes");
  if (liq_set_max_colors(attr.get(), k) != LIQ_OK) throw std::runtime_error("libimagequant: bad k");
  if (speed != 0 && liq_set_speed(attr.get(), speed) != LIQ_OK) {
    throw std::runtime_error("libimagequant: bad speed " + std::to_string(speed));
  }
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  std::unique_ptr<liq_image, void (*)(liq_image*)> image(
      liq_image_create_rgba(attr.get(), rgba.data, rgba.cols, rgba.rows, 0), liq_image_destroy);
  if (!image) throw std::runtime_error("libimagequant: cannot wrap the image");
  liq_result* raw = nullptr;
  if (liq_image_quantize(image.get(), attr.get(), &raw) != LIQ_OK || raw == nullptr) {
    throw std::runtime_error("libimagequant: quantization failed");
  }
  std::unique_ptr<liq_result, void (*)(liq_result*)> result(raw, liq_result_destroy);
  liq_set_dithering_level(result.get(), 0.0F);
  QuantizedImage out;
  out.labels.resize(bgr.total());
  if (liq_write_remapped_image(result.get(), image.get(), out.labels.data(), out.labels.size()) !=
      LIQ_OK) {
    throw std::runtime_error("libimagequant: remapping failed");
  }
  const liq_palette* pal = liq_get_palette(result.get());
  for (unsigned i = 0; i < pal->count; ++i) {
    out.palette_bgr.emplace_back(pal->entries[i].b, pal->entries[i].g, pal->entries[i].r);
  }
  return out;
}

}  // namespace easel::peers
