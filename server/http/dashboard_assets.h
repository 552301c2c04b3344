// Copyright 2026 The hevsize Authors.
//
// The dashboard page's files (server/http/dashboard/*), embedded into the binary
// at build time (cmake/embed_files.cmake generates dashboard_assets.cc from
// them), so the server serves the page without reading any file and the
// page loads nothing from the internet.
//
// Immutable; thread-safe.
#ifndef HEVSIZE_SERVER_HTTP_DASHBOARD_ASSETS_H_
#define HEVSIZE_SERVER_HTTP_DASHBOARD_ASSETS_H_

#include <string_view>

namespace hevsize::server {

struct DashboardAsset {
  std::string_view path;          // "/index.html", "/dashboard.js", ...
  std::string_view content_type;  // "text/html; charset=utf-8", ...
  std::string_view body;
};

// The asset served at `path` ("/" is "/index.html"), or nullptr.
const DashboardAsset* FindDashboardAsset(std::string_view path);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_DASHBOARD_ASSETS_H_
