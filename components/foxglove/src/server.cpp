// All of Berth's Boost.Beast code (heavy to compile: one translation unit, kept out of unity
// batches). One I/O thread runs every socket; sessions and their queues are touched only there.
#include "berth/foxglove/server.hpp"

#include "berth/core/log.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <deque>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

namespace berth::foxglove {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

namespace {

struct Outgoing {
  bool binary = false;
  std::string text;
  std::array<std::uint8_t, kMessageDataHeaderSize> header{};
  std::shared_ptr<const std::vector<std::uint8_t>> payload;
  std::size_t bytes() const { return binary ? header.size() + payload->size() : text.size(); }
};

struct Counters {
  std::atomic<std::uint64_t> clients_now{0}, clients_total{0}, clients_dropped{0}, clients_refused{0};
  std::atomic<std::uint64_t> frames_sent{0}, frames_dropped{0}, bytes_sent{0}, bad_messages{0};
  std::atomic<std::uint64_t> samples_in{0}, samples_dropped{0};
};

class FoxSession;

}  // namespace

struct Server::Impl {
  ServerOptions opt;
  std::vector<Channel> channels;
  std::set<std::uint32_t> channel_ids, latched;
  std::string advertise;
  Counters c;
  std::atomic<int> backlog{0};
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  // I/O thread only:
  std::set<std::shared_ptr<FoxSession>> sessions;
  std::map<std::uint32_t, std::pair<std::uint64_t, std::shared_ptr<const std::vector<std::uint8_t>>>> last;

  void acceptNext();
  void dispatch(std::uint32_t channel, std::uint64_t ns, const std::shared_ptr<const std::vector<std::uint8_t>>& cdr);
};

namespace {

std::string foxSessionId() {
  std::random_device rd;
  return std::to_string(rd()) + std::to_string(rd());
}

class FoxSession : public std::enable_shared_from_this<FoxSession> {
 public:
  FoxSession(Server::Impl& srv, tcp::socket socket) : srv_(srv), ws_(std::move(socket)) {
    beast::error_code ec;
    const auto ep = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
    peer_ = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  void run() {
    parser_.header_limit(16 * 1024);
    parser_.body_limit(0);
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
    http::async_read(ws_.next_layer(), buf_, parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRequest(ec); });
  }

  void deliver(std::uint32_t channel, std::uint64_t ns, const std::shared_ptr<const std::vector<std::uint8_t>>& cdr) {
    const auto it = by_channel_.find(channel);
    if (it == by_channel_.end() || closed_) return;
    Outgoing m;
    m.binary = true;
    m.header = messageDataHeader(it->second, ns);
    m.payload = cdr;
    push(std::move(m));
  }

  void close(const std::string& why, bool dropped) {
    if (closed_) return;
    closed_ = true;
    if (accepted_) srv_.c.clients_now--;
    if (dropped) srv_.c.clients_dropped++;
    if (dropped) berth::logLine(srv_.opt.name, "WARN", "client " + peer_ + " dropped: " + why);
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
    srv_.sessions.erase(shared_from_this());
  }

 private:
  void onRequest(beast::error_code ec) {
    if (ec) return close("handshake: " + ec.message(), true);
    const auto& req = parser_.get();
    const std::string proto = chooseSubprotocol(std::string(req[http::field::sec_websocket_protocol]));
    if (!websocket::is_upgrade(req) || proto.empty()) return refuse(req.version());
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::seconds(srv_.opt.idle_timeout_s);
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator([proto, name = srv_.opt.name](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, proto);
      res.set(http::field::server, name);
    }));
    ws_.read_message_max(srv_.opt.max_message_bytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code e) { self->onAccept(e); });
  }

  // Not a Foxglove client (no upgrade, or no subprotocol of ours): an HTTP 400 that says why.
  void refuse(unsigned version) {
    auto res = std::make_shared<http::response<http::string_body>>(http::status::bad_request, version);
    res->set(http::field::content_type, "text/plain");
    res->body() = "berth_foxglove: expected a WebSocket upgrade offering subprotocol foxglove.websocket.v1 or "
                  "foxglove.sdk.v1\n";
    res->prepare_payload();
    srv_.c.clients_refused++;
    http::async_write(ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      self->close("refused", false);
    });
  }

  void onAccept(beast::error_code ec) {
    if (ec) return close("accept: " + ec.message(), true);
    accepted_ = true;
    srv_.c.clients_now++;
    srv_.c.clients_total++;
    pushText(serverInfoJson(srv_.opt.name, foxSessionId()));
    pushText(srv_.advertise);
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRead(ec); });
  }

  void onRead(beast::error_code ec) {
    if (closed_) return;
    if (ec == websocket::error::closed || ec == net::error::eof || ec == net::error::connection_reset) {
      return close("left", false);  // the client went away: not a drop
    }
    if (ec) return close("read: " + ec.message(), true);  // message_too_big, timeouts, resets
    if (!ws_.got_text()) {
      bad("binary client messages are not supported (no clientPublish capability)");
    } else {
      handle(beast::buffers_to_string(in_.data()));
    }
    in_.consume(in_.size());
    read();
  }

  void handle(const std::string& text) {
    const ClientOp op = parseClientMessage(text);
    if (op.kind == ClientOp::Kind::kInvalid) return bad(op.error);
    for (const auto& [sub, channel] : op.subscriptions) subscribe(sub, channel);
    for (const auto sub : op.unsubscriptions) {
      const auto it = subs_.find(sub);
      if (it == subs_.end()) {
        bad("unsubscribe: unknown subscription id " + std::to_string(sub));
        continue;
      }
      by_channel_.erase(it->second);
      subs_.erase(it);
    }
  }

  void subscribe(std::uint32_t sub, std::uint32_t channel) {
    if (!srv_.channel_ids.count(channel)) return bad("subscribe: unknown channel id " + std::to_string(channel));
    if (subs_.count(sub)) return bad("subscribe: subscription id " + std::to_string(sub) + " already in use");
    if (by_channel_.count(channel)) return bad("subscribe: already subscribed to channel " + std::to_string(channel));
    subs_[sub] = channel;
    by_channel_[channel] = sub;
    const auto it = srv_.last.find(channel);
    if (it != srv_.last.end()) deliver(channel, it->second.first, it->second.second);  // latched
  }

  void bad(const std::string& why) {
    srv_.c.bad_messages++;
    pushText(statusJson(status_level::kError, why));
  }

  void pushText(std::string text) {
    Outgoing m;
    m.text = std::move(text);
    push(std::move(m));
  }

  // Bounded: beyond queue_frames / queue_bytes the oldest queued messageData goes (counted); a
  // client that also lets status replies pile up (it floods us and reads nothing) is dropped.
  void push(Outgoing m) {
    queued_bytes_ += m.bytes();
    queue_.push_back(std::move(m));
    for (auto it = queue_.begin(); it != queue_.end() && (queue_.size() > srv_.opt.queue_frames ||
                                                          queued_bytes_ > srv_.opt.queue_bytes);) {
      if (!it->binary) {
        ++it;
        continue;
      }
      queued_bytes_ -= it->bytes();
      it = queue_.erase(it);
      srv_.c.frames_dropped++;
    }
    if (queue_.size() > 4 * srv_.opt.queue_frames) return close("send queue overflow (status replies)", true);
    writeNext();
  }

  void writeNext() {
    if (inflight_ || queue_.empty() || closed_) return;
    inflight_ = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= inflight_->bytes();
    ws_.binary(inflight_->binary);
    auto done = [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->onWrite(ec, n); };
    if (inflight_->binary) {
      bufs_ = {net::buffer(inflight_->header), net::buffer(*inflight_->payload)};
      ws_.async_write(bufs_, std::move(done));
    } else {
      ws_.async_write(net::buffer(inflight_->text), std::move(done));
    }
  }

  void onWrite(beast::error_code ec, std::size_t n) {
    if (closed_) return;
    if (ec) return close("write: " + ec.message(), true);
    if (inflight_->binary) srv_.c.frames_sent++;
    srv_.c.bytes_sent += n;
    inflight_.reset();
    writeNext();
  }

  Server::Impl& srv_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buf_, in_;
  http::request_parser<http::empty_body> parser_;
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  std::optional<Outgoing> inflight_;
  std::array<net::const_buffer, 2> bufs_;
  std::map<std::uint32_t, std::uint32_t> subs_, by_channel_;  // sub -> channel, channel -> sub
  std::string peer_;
  bool accepted_ = false, closed_ = false;
};

}  // namespace

void Server::Impl::acceptNext() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      if (sessions.size() >= opt.max_clients) {
        c.clients_refused++;
        socket.close(ec);
      } else {
        auto s = std::make_shared<FoxSession>(*this, std::move(socket));
        sessions.insert(s);
        s->run();
      }
    }
    acceptNext();
  });
}

void Server::Impl::dispatch(std::uint32_t channel, std::uint64_t ns,
                            const std::shared_ptr<const std::vector<std::uint8_t>>& cdr) {
  if (latched.count(channel)) last[channel] = {ns, cdr};
  const auto copy = sessions;  // deliver may drop a session
  for (const auto& s : copy) s->deliver(channel, ns, cdr);
}

AddressKind classifyAddress(const std::string& address) {
  beast::error_code ec;
  const auto addr = net::ip::make_address(address, ec);
  if (ec) return AddressKind::kInvalid;
  return addr.is_loopback() ? AddressKind::kLoopback : AddressKind::kOther;
}

Server::Server(const ServerOptions& options, std::vector<Channel> channels, std::vector<std::uint32_t> latched)
    : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
  impl_->channels = std::move(channels);
  for (const auto& ch : impl_->channels) impl_->channel_ids.insert(ch.id);
  impl_->latched.insert(latched.begin(), latched.end());
  impl_->advertise = advertiseJson(impl_->channels);
  const std::string where = options.address + ":" + std::to_string(options.port);
  beast::error_code ec;
  const auto addr = net::ip::make_address(options.address, ec);
  if (ec) throw std::runtime_error("address '" + options.address + "': " + ec.message());
  const tcp::endpoint ep(addr, static_cast<unsigned short>(options.port));
  auto& a = impl_->acceptor;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
}

Server::~Server() { stop(); }

void Server::start() {
  impl_->acceptNext();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

void Server::stop() {
  if (!impl_->thread.joinable()) return;
  net::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    const auto copy = impl_->sessions;
    for (const auto& s : copy) s->close("server stopping", false);
    impl_->ioc.stop();
  });
  impl_->thread.join();
}

int Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::publish(std::uint32_t channel_id, std::uint64_t receive_ns,
                     std::shared_ptr<const std::vector<std::uint8_t>> cdr) {
  constexpr int kMaxBacklog = 4096;  // samples handed over but not yet dispatched
  impl_->c.samples_in++;
  if (impl_->backlog.fetch_add(1) >= kMaxBacklog) {
    impl_->backlog--;
    impl_->c.samples_dropped++;
    return;
  }
  net::post(impl_->ioc, [impl = impl_.get(), channel_id, receive_ns, cdr = std::move(cdr)] {
    impl->backlog--;
    impl->dispatch(channel_id, receive_ns, cdr);
  });
}

ServerStats Server::stats() const {
  const auto& c = impl_->c;
  return {c.clients_now, c.clients_total, c.clients_dropped, c.clients_refused, c.frames_sent,
          c.frames_dropped, c.bytes_sent, c.bad_messages, c.samples_in, c.samples_dropped};
}

}  // namespace berth::foxglove
