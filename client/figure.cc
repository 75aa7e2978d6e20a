#include "figure.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace fringe {
namespace {

using Rgb = std::array<float, 3>;

constexpr const char* kFont = "DejaVuSans";
constexpr int kFontSize = 13;
constexpr int kLeft = 78, kRight = 96, kTop = 30, kBottom = 50, kBar = 16;

// Matplotlib's viridis at nine evenly spaced stops (sRGB, display-encoded).
constexpr std::array<Rgb, 9> kViridis = {{{0.267f, 0.005f, 0.329f},
                                          {0.278f, 0.175f, 0.483f},
                                          {0.229f, 0.322f, 0.546f},
                                          {0.173f, 0.449f, 0.558f},
                                          {0.128f, 0.567f, 0.551f},
                                          {0.153f, 0.683f, 0.502f},
                                          {0.369f, 0.789f, 0.383f},
                                          {0.678f, 0.864f, 0.190f},
                                          {0.993f, 0.906f, 0.144f}}};

Rgb Viridis(double t) {
  t = std::clamp(t, 0.0, 1.0) * (kViridis.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kViridis.size() - 2);
  const float f = static_cast<float>(t - i);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = kViridis[i][k] + f * (kViridis[i + 1][k] - kViridis[i][k]);
  return c;
}

float Srgb(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return static_cast<float>(linear <= 0.0031308 ? 12.92 * linear
                                                : 1.055 * std::pow(linear, 1 / 2.4) - 0.055);
}

// The plot's size for `n` samples: one pixel a sample within [lo, hi],
// else stretched or averaged to the nearest bound.
int PlotSize(int n, int lo, int hi) { return std::clamp(n, lo, hi); }

std::string Label(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return text;
}

class Canvas {
 public:
  Canvas(int w, int h) : buf_(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)) {
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(buf_, white);
  }
  void Set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= buf_.spec().width || y >= buf_.spec().height) return;
    buf_.setpixel(x, y, c.data());
  }
  void Line(int x0, int y0, int x1, int y1) {  // horizontal or vertical, black
    for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
      for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x) Set(x, y, {0, 0, 0});
  }
  // Text with its anchor: align 0 left, 1 centre, 2 right; baseline at y.
  void Text(int x, int y, const std::string& text, int align) {
    const OIIO::ROI size = OIIO::ImageBufAlgo::text_size(text, kFontSize, kFont);
    if (!size.defined()) return;  // no font: the ticks stay, without numbers
    const int w = size.xend - size.xbegin;
    const float black[3] = {0, 0, 0};
    OIIO::ImageBufAlgo::render_text(buf_,
                                    x - (align == 1   ? w / 2
                                         : align == 2 ? w
                                                      : 0),
                                    y, text, kFontSize, kFont, black);
  }
  Image ToImage() const {
    const OIIO::ImageSpec& spec = buf_.spec();
    Image out(spec.width, spec.height, {"R", "G", "B"}, ImageEncoding::kDisplay);
    buf_.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, out.pixels.data());
    return out;
  }

 private:
  OIIO::ImageBuf buf_;
};

}  // namespace

std::vector<double> NiceTicks(double a, double b, int target) {
  const double lo = std::min(a, b), hi = std::max(a, b), span = hi - lo;
  if (!(span > 0) || !std::isfinite(span)) return {lo};
  const double raw = span / std::max(1, target),
               power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-9 * step ? 0.0 : t);
  }
  return ticks;
}

Image CarpetFigure(const Image& carpet, const FigureAxis& x, const FigureAxis& y,
                   const std::string& value_label) {
  const int nx = std::max(1, carpet.width), ny = std::max(1, carpet.height);
  const int pw = PlotSize(nx, 480, 1024), ph = PlotSize(ny, 240, 768);
  Canvas canvas(kLeft + pw + kRight, kTop + ph + kBottom);
  const int channels = carpet.channel_count();
  const bool rgb = channels == 3;
  float peak = 0;
  for (float v : carpet.pixels) peak = std::max(peak, v);
  const double scale = peak > 0 ? 1.0 / peak : 1.0;
  // Each plot pixel: the mean of the samples it covers (at least one).
  for (int py = 0; py < ph; ++py) {
    const int y0 = py * ny / ph, y1 = std::max(y0 + 1, (py + 1) * ny / ph);
    for (int px = 0; px < pw; ++px) {
      const int x0 = px * nx / pw, x1 = std::max(x0 + 1, (px + 1) * nx / pw);
      double sum[3] = {0, 0, 0};
      for (int sy = y0; sy < y1; ++sy)
        for (int sx = x0; sx < x1; ++sx)
          for (int c = 0; c < std::min(channels, 3); ++c) sum[c] += carpet.at(sx, sy, c);
      const double cells = double(x1 - x0) * (y1 - y0);
      Rgb colour;
      if (rgb) {
        for (int c = 0; c < 3; ++c) colour[c] = Srgb(sum[c] / cells * scale);
      } else {
        colour = Viridis(sum[0] / cells * scale);
      }
      canvas.Set(kLeft + px, kTop + py, colour);
    }
  }
  // The frame, ticks and labels. A sample's centre i lies at (i + 0.5) / n of the axis.
  canvas.Line(kLeft - 1, kTop - 1, kLeft + pw, kTop - 1);
  canvas.Line(kLeft - 1, kTop + ph, kLeft + pw, kTop + ph);
  canvas.Line(kLeft - 1, kTop - 1, kLeft - 1, kTop + ph);
  canvas.Line(kLeft + pw, kTop - 1, kLeft + pw, kTop + ph);
  auto place = [](double v, const FigureAxis& a, int n, int pixels) {
    const double f = n > 1 && a.last != a.first ? (v - a.first) / (a.last - a.first) : 0.5;
    return static_cast<int>(std::lround(((f * (n - 1) + 0.5) / n) * pixels - 0.5));
  };
  for (double t : NiceTicks(x.first, x.last)) {
    const int px = kLeft + place(t, x, nx, pw);
    canvas.Line(px, kTop + ph, px, kTop + ph + 5);
    canvas.Text(px, kTop + ph + 19, Label(t), 1);
  }
  canvas.Text(kLeft + pw / 2, kTop + ph + 40, x.label, 1);
  for (double t : NiceTicks(y.first, y.last)) {
    const int py = kTop + place(t, y, ny, ph);
    canvas.Line(kLeft - 6, py, kLeft - 1, py);
    canvas.Text(kLeft - 9, py + 5, Label(t), 2);
  }
  canvas.Text(kLeft - 9, kTop - 10, y.label, 0);
  // The colour bar (one channel): 0 at the bottom to the peak at the top.
  if (!rgb) {
    const int bx = kLeft + pw + 18;
    for (int py = 0; py < ph; ++py) {
      const Rgb c = Viridis(1.0 - (py + 0.5) / ph);
      for (int k = 0; k < kBar; ++k) canvas.Set(bx + k, kTop + py, c);
    }
    canvas.Line(bx - 1, kTop - 1, bx + kBar, kTop - 1);
    canvas.Line(bx - 1, kTop + ph, bx + kBar, kTop + ph);
    canvas.Line(bx - 1, kTop - 1, bx - 1, kTop + ph);
    canvas.Line(bx + kBar, kTop - 1, bx + kBar, kTop + ph);
    char top[32];
    std::snprintf(top, sizeof top, "%.3g", peak);
    canvas.Text(bx + kBar + 4, kTop + 10, top, 0);
    canvas.Text(bx + kBar + 4, kTop + ph, "0", 0);
    canvas.Text(bx - 4, kTop - 10, value_label, 0);
  }
  return canvas.ToImage();
}

}  // namespace fringe
