#pragma once
// The page of `ama-ground serve` (live/index.html, app.js, style.css), embedded in the binary at
// build time (embed_assets.cmake): nothing is fetched from elsewhere.

#include <string_view>

namespace ama::live::assets {

extern const std::string_view kIndexHtml;
extern const std::string_view kAppJs;
extern const std::string_view kStyleCss;

}  // namespace ama::live::assets
