// Text for XML and HTML content and attribute values, shared by the SVG plots and the viewer page.
#pragma once

#include <string>

namespace viaface::render {

/// `text` with & < > " ' escaped, so it can stand inside an element or a quoted attribute.
std::string EscapeMarkup(const std::string& text);

}  // namespace viaface::render
