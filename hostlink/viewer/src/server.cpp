// HTTP + WebSocket with Boost.Beast: bounded requests, per-client bounded queues, one thread.
#include "vigil/viewer/server.hpp"

#include <time.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <functional>
#include <optional>
#include <fstream>
#include <set>
#include <sstream>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "vigil/core/limits.hpp"

namespace vigil::viewer {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Largest file the server reads into memory (the page bundle, a mesh).
constexpr std::uintmax_t kMaxServedFileBytes = kMaxMeshFileBytes.bytes;

const char* mime(const std::filesystem::path& p) {
  const std::string e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css; charset=utf-8";
  if (e == ".json") return "application/json";
  if (e == ".png") return "image/png";
  return "application/octet-stream";
}

class WsSession;

/// Everything the sessions share (one thread: no locks).
struct Hub {
  Feed& feed;
  const ServedFiles& files;
  std::set<WsSession*> clients;
  std::size_t http_sessions = 0;
  std::uint64_t requests = 0, bad_requests = 0, ws_dropped_messages = 0, refused_clients = 0;
  [[nodiscard]] std::size_t sessions() const { return http_sessions + clients.size(); }
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Hub& hub) : ws_(std::move(socket)), hub_(hub) {}
  ~WsSession() { hub_.clients.erase(this); }

  void start(http::request<http::empty_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kViewerMaxWsMessageBytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->hub_.clients.insert(self.get());
      self->hub_.feed.on_client();
      if (const std::string l = self->hub_.feed.latest(); l.find("\"have_state\":false") == std::string::npos) {
        self->send(std::make_shared<const std::string>(l));
      }
      self->read();
    });
  }

  void send(std::shared_ptr<const std::string> msg) {
    if (queue_.size() >= kViewerMaxQueuedMessages) {
      // A slow client loses its oldest unsent samples, never the server's memory.
      queue_.erase(queue_.begin() + (writing_ ? 1 : 0));
      ++hub_.ws_dropped_messages;
    }
    queue_.push_back(std::move(msg));
    if (!writing_) write();
  }

  void close() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  void write() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->queue_.pop_front();
      self->writing_ = false;
      if (ec) return self->close();
      if (!self->queue_.empty()) self->write();
    });
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->hub_.clients.erase(self.get());
        return;
      }
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      const nlohmann::json cmd = nlohmann::json::parse(text, nullptr, false);
      std::string err = cmd.is_discarded() ? "not JSON" : self->hub_.feed.command(cmd, mono_ns());
      if (!err.empty()) {
        self->send(std::make_shared<const std::string>(nlohmann::json{{"type", "error"}, {"error", err}}.dump()));
      }
      self->read();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  Hub& hub_;
  beast::flat_buffer in_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool writing_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Hub& hub) : stream_(std::move(socket)), hub_(hub) { ++hub_.http_sessions; }
  ~HttpSession() { --hub_.http_sessions; }

  void start() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(kViewerMaxHeaderBytes));
    parser_->body_limit(0);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec == http::error::end_of_stream) return self->shutdown();
      if (ec) {
        if (ec != beast::error::timeout && ec != asio::error::operation_aborted &&
            ec != asio::error::connection_reset) {
          ++self->hub_.bad_requests;
          self->reply_error(http::status::bad_request, "bad request: " + ec.message(), 11, false);
        }
        return;
      }
      self->handle(self->parser_->release());
    });
  }

  void shutdown() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  void handle(http::request<http::empty_body> req) {
    ++hub_.requests;
    std::string path(req.target());
    if (const auto q = path.find('?'); q != std::string::npos) path.resize(q);
    if (path == "/ws") {
      if (!websocket::is_upgrade(req)) return reply_error(http::status::bad_request, "/ws is a WebSocket", req.version(), req.keep_alive());
      if (hub_.sessions() > kViewerMaxClients) {
        ++hub_.refused_clients;
        return reply_error(http::status::service_unavailable, "too many clients", req.version(), false);
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), hub_)->start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return reply_error(http::status::method_not_allowed, "only GET and HEAD", req.version(), req.keep_alive());
    }
    if (path == "/api/state") return reply(http::status::ok, "application/json", hub_.feed.latest(), req);
    if (path == "/api/cell") return reply(http::status::ok, "application/json", hub_.files.cell_json, req);
    if (path == "/api/status") {
      nlohmann::json j = hub_.feed.status();
      j["server"] = {{"clients", hub_.clients.size()},     {"requests", hub_.requests},
                     {"bad_requests", hub_.bad_requests},  {"ws_dropped_messages", hub_.ws_dropped_messages},
                     {"refused_clients", hub_.refused_clients}};
      return reply(http::status::ok, "application/json", j.dump(), req);
    }
    const auto it = hub_.files.files.find(path == "/" ? "/index.html" : path);
    if (it == hub_.files.files.end()) {
      return reply_error(http::status::not_found, "no such page: " + path.substr(0, 200), req.version(), req.keep_alive());
    }
    std::error_code fec;
    const auto size = std::filesystem::file_size(it->second, fec);
    if (fec || size > kMaxServedFileBytes) {
      return reply_error(http::status::internal_server_error, "cannot read " + it->second.string(), req.version(), false);
    }
    std::ifstream in(it->second, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in && !in.eof()) {
      return reply_error(http::status::internal_server_error, "cannot read " + it->second.string(), req.version(), false);
    }
    reply(http::status::ok, mime(it->second), body.str(), req);
  }

  void reply(http::status status, const char* type, std::string body, const http::request<http::empty_body>& req) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version());
    res->set(http::field::server, "vigil-view");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req.keep_alive());
    if (req.method() != http::verb::head) res->body() = std::move(body);
    res->prepare_payload();
    send(res);
  }

  void reply_error(http::status status, const std::string& text, unsigned version, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, version);
    res->set(http::field::server, "vigil-view");
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->keep_alive(keep_alive);
    res->body() = text + "\n";
    res->prepare_payload();
    send(res);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res) {
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (!res->keep_alive()) return self->shutdown();
      self->read();
    });
  }

  beast::tcp_stream stream_;
  Hub& hub_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
};

}  // namespace

int serve(const ServerOptions& opt, Feed& feed, const ServedFiles& files, const std::atomic<bool>& stop) {
  // The hub first: sessions still queued on the context when it is destroyed use it.
  Hub hub{feed, files, {}, 0, 0, 0, 0, 0};
  asio::io_context io;
  beast::error_code ec;
  const auto address = asio::ip::make_address(opt.bind_address, ec);
  if (ec) {
    std::fprintf(stderr, "vigil-view: --bind %s: not an IP address\n", opt.bind_address.c_str());
    return 2;
  }
  tcp::acceptor acceptor(io);
  const tcp::endpoint ep(address, opt.port);
  acceptor.open(ep.protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(ep, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    std::fprintf(stderr, "vigil-view: cannot listen on %s:%u: %s\n", opt.bind_address.c_str(), opt.port,
                 ec.message().c_str());
    return 1;
  }
  const auto port = acceptor.local_endpoint().port();
  std::printf("vigil-view: serving http://%s:%u/\n", opt.bind_address.c_str(), port);
  std::fflush(stdout);

  std::function<void()> accept;
  accept = [&] {
    acceptor.async_accept([&](beast::error_code aec, tcp::socket socket) {
      if (aec) {
        if (aec != asio::error::operation_aborted) accept();
        return;
      }
      if (hub.sessions() >= kViewerMaxClients + 4) {
        ++hub.refused_clients;  // closed at once: the limit bounds memory and file descriptors
      } else {
        std::make_shared<HttpSession>(std::move(socket), hub)->start();
      }
      accept();
    });
  };
  accept();

  const std::int64_t t0 = mono_ns();
  const std::int64_t end = opt.duration_s > 0 ? t0 + static_cast<std::int64_t>(opt.duration_s * 1e9) : INT64_MAX;
  asio::steady_timer timer(io);
  std::vector<std::string> out;
  std::function<void()> tick;
  tick = [&] {
    const std::int64_t now = mono_ns();
    if (stop.load(std::memory_order_relaxed) || now >= end) {
      beast::error_code cec;
      acceptor.close(cec);
      for (WsSession* c : std::set<WsSession*>(hub.clients)) c->close();
      io.stop();
      return;
    }
    out.clear();
    feed.poll(now, out);
    for (std::string& m : out) {
      const auto msg = std::make_shared<const std::string>(std::move(m));
      for (WsSession* c : hub.clients) c->send(msg);
    }
    timer.expires_after(std::chrono::nanoseconds(opt.poll_period_ns));
    timer.async_wait([&](beast::error_code tec) {
      if (!tec) tick();
    });
  };
  tick();
  io.run();
  return 0;
}

}  // namespace vigil::viewer
