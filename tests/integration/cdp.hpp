// A small Chrome DevTools Protocol client for the browser tests: starts headless Chromium
// (Debian's package) with a debugging port, attaches to its page over a WebSocket (Boost.Beast)
// and runs Runtime.evaluate / Page.captureScreenshot. Test-only: throws on any failure.
#pragma once

#include <png.h>

#include <chrono>
#include <cstring>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/core/detail/base64.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "process.hpp"

namespace vigil::test {

/// Debian's chromium binary (or $VIGIL_CHROMIUM).
inline std::string chromium_binary() { return env_or("VIGIL_CHROMIUM", "/usr/bin/chromium"); }

/// GET http://127.0.0.1:port/target; the body (throws on a connection error).
inline std::string http_get(unsigned short port, const std::string& target) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::seconds(10));
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  http::write(stream, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(stream, buf, res);
  beast::error_code ec;
  stream.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  return std::to_string(res.result_int()) + "\n" + res.body();
}

class Browser {
 public:
  /// Starts headless Chromium (WebGL through SwiftShader) and attaches to its first page.
  explicit Browser(const fs::path& dir)
      : log_(dir / "chromium.log"),
        proc_(chromium_binary(),
              {"--headless=new", "--no-sandbox", "--no-first-run", "--disable-extensions",
               "--disable-dev-shm-usage", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
               "--window-size=1280,800", "--remote-debugging-address=127.0.0.1",
               "--remote-debugging-port=0",
               "--user-data-dir=" + (dir / "chromium-profile").string(), "about:blank"},
              log_) {
    const std::regex re("DevTools listening on ws://127\\.0\\.0\\.1:([0-9]+)/");
    std::smatch m;
    for (int i = 0; i < 600; ++i) {
      const std::string text = slurp(log_);
      if (std::regex_search(text, m, re)) {
        port_ = static_cast<unsigned short>(std::stoi(m[1]));
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (port_ == 0)
      throw std::runtime_error("chromium did not open its debugging port: " + slurp(log_));
    std::string ws_path;
    for (int i = 0; i < 100 && ws_path.empty(); ++i) {
      const std::string r = http_get(port_, "/json/list");
      const auto j = nlohmann::json::parse(r.substr(r.find('\n') + 1), nullptr, false);
      if (j.is_array()) {
        for (const auto& t : j) {
          if (t.value("type", "") == "page" && t.contains("webSocketDebuggerUrl")) {
            const std::string url = t["webSocketDebuggerUrl"];
            ws_path = url.substr(url.find('/', std::strlen("ws://")));
            break;
          }
        }
      }
      if (ws_path.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (ws_path.empty()) throw std::runtime_error("chromium has no page target");
    ws_.next_layer().connect(
        boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port_));
    ws_.read_message_max(64u << 20);
    ws_.handshake("127.0.0.1:" + std::to_string(port_), ws_path);
  }
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;
  ~Browser() {
    boost::beast::error_code ec;
    ws_.next_layer().close(ec);
    proc_.kill_now();
  }

  /// One CDP command; returns its "result" (throws on an "error" answer).
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object()) {
    const int id = ++id_;
    ws_.text(true);
    ws_.write(boost::asio::buffer(
        nlohmann::json{{"id", id}, {"method", method}, {"params", params}}.dump()));
    for (;;) {
      boost::beast::flat_buffer buf;
      ws_.read(buf);
      const auto j =
          nlohmann::json::parse(boost::beast::buffers_to_string(buf.data()), nullptr, false);
      if (j.is_discarded() || !j.contains("id") || j["id"] != id) continue;  // events
      if (j.contains("error")) throw std::runtime_error(method + ": " + j["error"].dump());
      return j["result"];
    }
  }
  /// Evaluates a JavaScript expression in the page (promises awaited); its JSON value.
  nlohmann::json eval(const std::string& expression) {
    const auto r =
        call("Runtime.evaluate",
             {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (r.contains("exceptionDetails"))
      throw std::runtime_error("page threw: " + r["exceptionDetails"].dump());
    return r["result"].contains("value") ? r["result"]["value"] : nlohmann::json(nullptr);
  }
  /// Waits until `expression` is true in the page; false on timeout.
  bool wait_for(const std::string& expression, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      const auto v = eval("!!(" + expression + ")");
      if (v.is_boolean() && v.get<bool>()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  void navigate(const std::string& url) { call("Page.navigate", {{"url", url}}); }
  /// A PNG screenshot of the page, as bytes.
  std::string screenshot() {
    const auto r = call("Page.captureScreenshot", {{"format", "png"}});
    const std::string b64 = r["data"];
    std::string out(boost::beast::detail::base64::decoded_size(b64.size()), '\0');
    const auto n = boost::beast::detail::base64::decode(out.data(), b64.data(), b64.size());
    out.resize(n.first);
    return out;
  }

 private:
  fs::path log_;
  Process proc_;
  unsigned short port_ = 0;
  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_{io_};
  int id_ = 0;
};

/// Distinct RGB colours of a PNG image (libpng); -1 when it is not a PNG.
inline long distinct_colours(const std::string& png_bytes) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, png_bytes.data(), png_bytes.size())) return -1;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) return -1;
  std::set<unsigned> colours;
  for (std::size_t i = 0; i + 2 < px.size(); i += 3)
    colours.insert(px[i] << 16 | px[i + 1] << 8 | px[i + 2]);
  return static_cast<long>(colours.size());
}

}  // namespace vigil::test
