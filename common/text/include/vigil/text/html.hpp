// Text into HTML and URLs, for the pages Vigil writes (the battery page, vigil-view's run list).
#pragma once

#include <string>

namespace vigil::text {

/// `&<>"'` as entities: safe in element text and in quoted attributes.
[[nodiscard]] std::string html_escape(const std::string& s);
/// Percent-encodes every byte a URL path does not hold as it is (letters, digits, `/._-~` stay).
[[nodiscard]] std::string url_path_escape(const std::string& path);

}  // namespace vigil::text
