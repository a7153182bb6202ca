// HTTP + WebSocket with Boost.Beast: bounded requests, per-client bounded queues, one thread.
#include "vigil/viewer/server.hpp"

#include <time.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <optional>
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

/// The value of `key` in a URL query ("run=a%2Fb&x=1"), percent-decoded; "" when absent.
std::string query_value(const std::string& query, const std::string& key) {
  std::size_t at = 0;
  while (at <= query.size()) {
    const std::size_t end = std::min(query.find('&', at), query.size());
    const std::string item = query.substr(at, end - at);
    if (item.compare(0, key.size() + 1, key + "=") == 0) {
      std::string out;
      for (std::size_t i = key.size() + 1; i < item.size(); ++i) {
        const auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
        if (item[i] == '%' && i + 2 < item.size() && hex(item[i + 1]) && hex(item[i + 2])) {
          out += static_cast<char>(std::stoi(item.substr(i + 1, 2), nullptr, 16));
          i += 2;
        } else {
          out += item[i] == '+' ? ' ' : item[i];
        }
      }
      return out;
    }
    at = end + 1;
  }
  return "";
}

/// Everything the sessions share (one thread: no locks).
struct Hub {
  Catalog& catalog;
  std::set<WsSession*> clients;
  std::size_t http_sessions = 0;
  std::uint64_t requests = 0, bad_requests = 0, ws_dropped_messages = 0, refused_clients = 0;
  [[nodiscard]] std::size_t sessions() const { return http_sessions + clients.size(); }
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Hub& hub, Feed& feed)
      : ws_(std::move(socket)), hub_(hub), feed_(feed) {
    hub_.catalog.attach(feed_);
  }
  ~WsSession() {
    hub_.clients.erase(this);
    hub_.catalog.detach(feed_);
  }
  [[nodiscard]] const Feed& feed() const noexcept { return feed_; }

  void start(const http::request<http::empty_body>& req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kViewerMaxWsMessageBytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->hub_.clients.insert(self.get());
      self->feed_.on_client();
      if (const std::string l = self->feed_.latest();
          l.find("\"have_state\":false") == std::string::npos) {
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
    ws_.async_write(asio::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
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
      std::string err = "not JSON";
      if (!cmd.is_discarded()) {
        const auto st = self->feed_.command(cmd, mono_ns());
        err = st ? "" : st.error().message;
      }
      if (!err.empty()) {
        self->send(std::make_shared<const std::string>(
            nlohmann::json{{"type", "error"}, {"error", err}}.dump()));
      }
      self->read();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  Hub& hub_;
  Feed& feed_;
  beast::flat_buffer in_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool writing_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Hub& hub) : stream_(std::move(socket)), hub_(hub) {
    ++hub_.http_sessions;
  }
  ~HttpSession() { --hub_.http_sessions; }

  void start() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(kViewerMaxHeaderBytes));
    parser_->body_limit(0);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec == http::error::end_of_stream) return self->shutdown();
                       if (ec) {
                         if (ec != beast::error::timeout && ec != asio::error::operation_aborted &&
                             ec != asio::error::connection_reset) {
                           ++self->hub_.bad_requests;
                           self->reply_error(http::status::bad_request,
                                             "bad request: " + ec.message(), 11, false);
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
    std::string path(req.target()), query;
    if (const auto q = path.find('?'); q != std::string::npos) {
      query = path.substr(q + 1);
      path.resize(q);
    }
    const std::string run = query_value(query, "run");
    // The feed a request names: ?run=NAME in a replay root, the only one otherwise.
    const auto named_feed = [&]() -> Feed* {
      auto f = hub_.catalog.feed(run);
      if (!f) {
        reply_error(http::status::not_found, f.error().message, req.version(), req.keep_alive());
        return nullptr;
      }
      return *f;
    };
    if (path == "/ws") {
      if (!websocket::is_upgrade(req))
        return reply_error(http::status::bad_request, "/ws is a WebSocket", req.version(),
                           req.keep_alive());
      if (hub_.sessions() > kViewerMaxClients) {
        ++hub_.refused_clients;
        return reply_error(http::status::service_unavailable, "too many clients", req.version(),
                           false);
      }
      Feed* f = named_feed();
      if (f == nullptr) return;
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), hub_, *f)->start(req);
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return reply_error(http::status::method_not_allowed, "only GET and HEAD", req.version(),
                         req.keep_alive());
    }
    if (path == "/" && run.empty()) {
      if (std::string page = hub_.catalog.index_page(); !page.empty()) {
        return reply(http::status::ok, "text/html; charset=utf-8", std::move(page), req);
      }
    }
    if (path == "/api/state" || path == "/api/cell" || path == "/api/status") {
      Feed* f = named_feed();
      if (f == nullptr) return;
      if (path == "/api/state")
        return reply(http::status::ok, "application/json", f->latest(), req);
      if (path == "/api/cell")
        return reply(http::status::ok, "application/json", hub_.catalog.cell_json(*f), req);
      nlohmann::json j = f->status();
      j["server"] = {{"clients", hub_.clients.size()},
                     {"requests", hub_.requests},
                     {"bad_requests", hub_.bad_requests},
                     {"ws_dropped_messages", hub_.ws_dropped_messages},
                     {"refused_clients", hub_.refused_clients}};
      return reply(http::status::ok, "application/json", j.dump(), req);
    }
    const std::filesystem::path* file = hub_.catalog.file(path == "/" ? "/index.html" : path);
    if (file == nullptr) {
      return reply_error(http::status::not_found, "no such page: " + path.substr(0, 200),
                         req.version(), req.keep_alive());
    }
    std::error_code fec;
    const auto size = std::filesystem::file_size(*file, fec);
    if (fec || size > kMaxServedFileBytes) {
      return reply_error(http::status::internal_server_error, "cannot read " + file->string(),
                         req.version(), false);
    }
    std::ifstream in(*file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in && !in.eof()) {
      return reply_error(http::status::internal_server_error, "cannot read " + file->string(),
                         req.version(), false);
    }
    reply(http::status::ok, mime(*file), body.str(), req);
  }

  void reply(http::status status, const char* type, std::string body,
             const http::request<http::empty_body>& req) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version());
    res->set(http::field::server, "vigil-view");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req.keep_alive());
    if (req.method() != http::verb::head) res->body() = std::move(body);
    res->prepare_payload();
    send(res);
  }

  void reply_error(http::status status, const std::string& text, unsigned version,
                   bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, version);
    res->set(http::field::server, "vigil-view");
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->keep_alive(keep_alive);
    res->body() = text + "\n";
    res->prepare_payload();
    send(res);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res) {
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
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

Result<Feed*, Error<ViewerError>> SingleCatalog::feed(const std::string& run) {
  if (run.empty()) return &feed_;
  return Error<ViewerError>{
      ViewerError::NotFound,
      "?run=: this viewer plays one source (run folders are named in --replay-root mode)"};
}

const std::filesystem::path* SingleCatalog::file(const std::string& url) const {
  const auto it = files_.files.find(url);
  return it == files_.files.end() ? nullptr : &it->second;
}

int serve(const ServerOptions& opt, Catalog& catalog, const std::atomic<bool>& stop) {
  // The hub first: sessions still queued on the context when it is destroyed use it.
  Hub hub{catalog, {}, 0, 0, 0, 0, 0};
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
    std::fprintf(stderr, "vigil-view: cannot listen on %s:%u: %s\n", opt.bind_address.c_str(),
                 opt.port, ec.message().c_str());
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
  const std::int64_t end =
      opt.duration_s > 0 ? t0 + static_cast<std::int64_t>(opt.duration_s * 1e9) : INT64_MAX;
  asio::steady_timer timer(io);
  std::vector<std::string> out;
  std::vector<Feed*> feeds;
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
    feeds.clear();
    catalog.feeds(feeds);
    for (Feed* feed : feeds) {
      out.clear();
      feed->poll(now, out);
      for (std::string& m : out) {
        const auto msg = std::make_shared<const std::string>(std::move(m));
        for (WsSession* c : hub.clients)
          if (&c->feed() == feed) c->send(msg);
      }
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
