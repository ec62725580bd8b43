#include "bihrt/bench/bench_chart.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "bihrt/bench/bench_layout.hpp"
#include "bihrt/bench/bench_report.hpp"

namespace bihrt {

namespace {

// Geometry in SVG user units (pixels when viewed at 100%).
constexpr double kBarWidth = 12.0;
constexpr double kBarGap = 2.0;
constexpr double kGroupGap = 26.0;
constexpr double kLeft = 72.0;  // room for the y axis labels and title
constexpr double kTop = 56.0;   // room for the title
constexpr double kPlotHeight = 340.0;
constexpr double kBottom = 56.0;  // room for the two-line group labels
constexpr double kLegendWidth = 180.0;

// Distinguishable on white, none of them the red that marks a failed check.
constexpr std::array<const char*, 9> kColours = {"#1f77b4", "#2ca02c", "#9467bd",
                                                 "#8c564b", "#ff7f0e", "#e377c2",
                                                 "#bcbd22", "#17becf", "#7f7f7f"};
constexpr const char* kFailColour = "#d00000";

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", value);
  return text;
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The decades the y axis spans: 10^low .. 10^high, at least one decade.
struct LogScale {
  int low = 0;
  int high = 1;

  static LogScale of(std::span<const BenchRow> rows) {
    double smallest = 0.0, largest = 0.0;
    for (const BenchRow& row : rows) {
      if (!(row.fps > 0.0) || !std::isfinite(row.fps)) continue;
      smallest = smallest > 0.0 ? std::min(smallest, row.fps) : row.fps;
      largest = std::max(largest, row.fps);
    }
    if (largest <= 0.0) return {};
    LogScale scale{int(std::floor(std::log10(smallest))), int(std::ceil(std::log10(largest)))};
    if (scale.high <= scale.low) scale.high = scale.low + 1;
    return scale;
  }
  /// Height above the x axis of `value`, clamped to the plot.
  double height(double value) const {
    if (!(value > 0.0)) return 0.0;
    const double f = (std::log10(value) - low) / double(high - low);
    return std::clamp(f, 0.0, 1.0) * kPlotHeight;
  }
};

std::string decade_label(int exponent) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::pow(10.0, exponent));
  return text;
}

struct Canvas {
  std::string svg;
  void line(double x1, double y1, double x2, double y2, const char* style) {
    svg += "<line x1=\"" + number(x1) + "\" y1=\"" + number(y1) + "\" x2=\"" + number(x2) +
           "\" y2=\"" + number(y2) + "\" " + style + "/>\n";
  }
  void text(double x, double y, const std::string& content, const char* style) {
    svg += "<text x=\"" + number(x) + "\" y=\"" + number(y) + "\" " + style + ">" +
           escape(content) + "</text>\n";
  }
};

void draw_axes(Canvas& canvas, const LogScale& scale, double plot_width) {
  const double axis_y = kTop + kPlotHeight;
  for (int e = scale.low; e <= scale.high; ++e) {
    const double y = axis_y - scale.height(std::pow(10.0, e));
    canvas.line(kLeft, y, kLeft + plot_width, y, "stroke=\"#d0d0d0\" stroke-width=\"1\"");
    canvas.text(kLeft - 6, y + 4, decade_label(e), "text-anchor=\"end\" font-size=\"11\"");
  }
  canvas.line(kLeft, kTop, kLeft, axis_y, "stroke=\"black\" stroke-width=\"1\"");
  canvas.line(kLeft, axis_y, kLeft + plot_width, axis_y, "stroke=\"black\" stroke-width=\"1\"");
  const std::string y_title = "frames per second (log scale)";
  canvas.svg += "<text transform=\"translate(18," + number(kTop + kPlotHeight / 2) +
                ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" + escape(y_title) +
                "</text>\n";
}

void draw_bar(Canvas& canvas, const BenchRow& row, const LogScale& scale, double x,
              const char* colour) {
  const double axis_y = kTop + kPlotHeight;
  const double height = scale.height(row.fps);
  const std::string stroke = row.checksum_ok ? std::string("none") : kFailColour;
  canvas.svg +=
      "<rect class=\"bar\" x=\"" + number(x) + "\" y=\"" + number(axis_y - height) + "\" width=\"" +
      number(kBarWidth) + "\" height=\"" + number(height) + "\" fill=\"" + colour + "\" stroke=\"" +
      stroke + "\" stroke-width=\"2\">" + "<title>" +
      escape(row.scene + " " + size_label({row.width, row.height}) + " " + row.strategy + ": " +
             format_fps(row.fps) + " fps" + (row.checksum_ok ? "" : " (check failed)")) +
      "</title></rect>\n";
  // The value, written upwards above the bar; a failed check gets a red cross instead.
  const double label_x = x + kBarWidth / 2 + 3;
  const double label_y = axis_y - height - 4;
  if (!row.checksum_ok) {
    const std::string style =
        std::string("text-anchor=\"middle\" font-size=\"12\" fill=\"") + kFailColour + "\"";
    canvas.text(x + kBarWidth / 2, label_y, "\u2717", style.c_str());
    return;
  }
  canvas.svg += "<text transform=\"translate(" + number(label_x) + "," + number(label_y) +
                ") rotate(-90)\" font-size=\"9\" fill=\"#333\">" + escape(format_fps(row.fps)) +
                "</text>\n";
}

void draw_legend(Canvas& canvas, const BenchLayout& layout, bool any_failed, double x) {
  double y = kTop + 4;
  for (std::size_t s = 0; s < layout.strategies.size(); ++s, y += 18) {
    canvas.svg += "<rect x=\"" + number(x) + "\" y=\"" + number(y) +
                  "\" width=\"12\" height=\"12\" fill=\"" + kColours[s % kColours.size()] +
                  "\"/>\n";
    canvas.text(x + 18, y + 10, layout.strategies[s], "font-size=\"12\"");
  }
  if (!any_failed) return;
  canvas.svg += "<rect x=\"" + number(x) + "\" y=\"" + number(y) +
                "\" width=\"12\" height=\"12\" fill=\"white\" stroke=\"" + kFailColour +
                "\" stroke-width=\"2\"/>\n";
  canvas.text(x + 18, y + 10, "check failed", "font-size=\"12\"");
}

}  // namespace

std::string bench_svg(std::span<const BenchRow> rows, const std::string& title) {
  const BenchLayout layout = BenchLayout::of(rows);
  const LogScale scale = LogScale::of(rows);
  const std::size_t groups = layout.scenes.size() * layout.sizes.size();
  const double group_width = double(layout.strategies.size()) * (kBarWidth + kBarGap) - kBarGap;
  const double plot_width = double(groups) * (group_width + kGroupGap) + kGroupGap;
  const double width = kLeft + plot_width + 20 + kLegendWidth;
  const double height = kTop + kPlotHeight + kBottom;

  Canvas canvas;
  canvas.svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(width) +
               "\" height=\"" + number(height) + "\" viewBox=\"0 0 " + number(width) + " " +
               number(height) + "\" font-family=\"sans-serif\">\n";
  canvas.svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  canvas.text(kLeft, 24, title, "font-size=\"15\" font-weight=\"bold\"");
  draw_axes(canvas, scale, plot_width);

  double x = kLeft + kGroupGap;
  for (std::size_t scene = 0; scene < layout.scenes.size(); ++scene) {
    for (std::size_t size = 0; size < layout.sizes.size(); ++size) {
      for (std::size_t s = 0; s < layout.strategies.size(); ++s) {
        const BenchRow* row = layout.find(scene, size, s);
        if (row != nullptr)
          draw_bar(canvas, *row, scale, x + double(s) * (kBarWidth + kBarGap),
                   kColours[s % kColours.size()]);
      }
      const double centre = x + group_width / 2;
      const double label_y = kTop + kPlotHeight + 18;
      canvas.text(centre, label_y, layout.scenes[scene], "text-anchor=\"middle\" font-size=\"12\"");
      canvas.text(centre, label_y + 15, size_label(layout.sizes[size]),
                  "text-anchor=\"middle\" font-size=\"11\" fill=\"#555\"");
      x += group_width + kGroupGap;
    }
  }
  const bool any_failed =
      std::any_of(rows.begin(), rows.end(), [](const BenchRow& row) { return !row.checksum_ok; });
  draw_legend(canvas, layout, any_failed, kLeft + plot_width + 20);
  return canvas.svg + "</svg>\n";
}

}  // namespace bihrt
