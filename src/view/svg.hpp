#pragma once
// A minimal SVG text builder for the figures (internal to the library).

#include <kinoatlas/model/model.hpp>

#include <fmt/format.h>

#include <string>
#include <vector>

namespace kinoatlas::detail {

class Svg {
 public:
  // `inline_in_html`: no XML prolog or namespace (HTML5 knows <svg>).
  Svg(double width, double height, const std::string& view_box, bool inline_in_html, const std::string& id = "");

  void raw(const std::string& text) { out_ += text; }
  void open_group(const std::string& attributes) { out_ += "<g " + attributes + ">\n"; }
  void close_group() { out_ += "</g>\n"; }
  // A nested drawing with its own coordinates, placed at `corner` with this size (a panel).
  void open_viewport(Vec2 corner, double width, double height, const std::string& view_box);
  void close_viewport() { out_ += "</svg>\n"; }
  void line(Vec2 a, Vec2 b, const std::string& style);
  void polyline(const std::vector<Vec2>& points, const std::string& style);
  void circle(Vec2 centre, double radius, const std::string& style);
  void rect(Vec2 corner, double width, double height, const std::string& style);
  // Text is never drawn in a mirrored frame: callers pass unflipped coordinates.
  void text(Vec2 at, const std::string& content, const std::string& style);

  std::string finish();

 private:
  std::string out_;
};

// "x,y x,y ..." with 4 decimals, the format of an SVG points attribute.
std::string svg_points(const std::vector<Vec2>& points);
// Escapes &, < and > for text content.
std::string xml_escape(const std::string& text);

}  // namespace kinoatlas::detail
