#include "svg.hpp"

namespace kinoatlas::detail {

Svg::Svg(double width, double height, const std::string& view_box, bool inline_in_html, const std::string& id) {
  if (!inline_in_html) out_ += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out_ += fmt::format(
      "<svg {}{}width=\"{:g}\" height=\"{:g}\" viewBox=\"{}\" "
      "font-family=\"sans-serif\">\n",
      inline_in_html ? "" : "xmlns=\"http://www.w3.org/2000/svg\" ", id.empty() ? "" : "id=\"" + id + "\" ", width,
      height, view_box);
}

void Svg::open_viewport(Vec2 corner, double width, double height, const std::string& view_box) {
  out_ += fmt::format("<svg x=\"{:g}\" y=\"{:g}\" width=\"{:g}\" height=\"{:g}\" viewBox=\"{}\">\n", corner.x(),
                      corner.y(), width, height, view_box);
}

void Svg::line(Vec2 a, Vec2 b, const std::string& style) {
  out_ += fmt::format("<line x1=\"{:.4f}\" y1=\"{:.4f}\" x2=\"{:.4f}\" y2=\"{:.4f}\" {}/>\n", a.x(), a.y(), b.x(),
                      b.y(), style);
}

void Svg::polyline(const std::vector<Vec2>& points, const std::string& style) {
  out_ += fmt::format("<polyline points=\"{}\" fill=\"none\" {}/>\n", svg_points(points), style);
}

void Svg::circle(Vec2 centre, double radius, const std::string& style) {
  out_ += fmt::format("<circle cx=\"{:.4f}\" cy=\"{:.4f}\" r=\"{:.4f}\" {}/>\n", centre.x(), centre.y(), radius, style);
}

void Svg::rect(Vec2 corner, double width, double height, const std::string& style) {
  out_ += fmt::format("<rect x=\"{:.4f}\" y=\"{:.4f}\" width=\"{:.4f}\" height=\"{:.4f}\" {}/>\n", corner.x(),
                      corner.y(), width, height, style);
}

void Svg::text(Vec2 at, const std::string& content, const std::string& style) {
  out_ += fmt::format("<text x=\"{:.4f}\" y=\"{:.4f}\" {}>{}</text>\n", at.x(), at.y(), style, xml_escape(content));
}

std::string Svg::finish() { return std::move(out_) + "</svg>\n"; }

std::string svg_points(const std::vector<Vec2>& points) {
  std::string s;
  for (const Vec2& p : points) s += fmt::format("{:.4f},{:.4f} ", p.x(), p.y());
  if (!s.empty()) s.pop_back();
  return s;
}

std::string xml_escape(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (c == '&')
      s += "&amp;";
    else if (c == '<')
      s += "&lt;";
    else if (c == '>')
      s += "&gt;";
    else
      s += c;
  }
  return s;
}

}  // namespace kinoatlas::detail
