// The Foxglove WebSocket server (Boost.Beast, all of it in src/server.cpp): one I/O thread
// accepts clients, sends each serverInfo and the advertised channels, handles subscribe /
// unsubscribe and writes messageData frames. publish() is called from the DDS listener threads
// and never blocks: it hands the sample to the I/O thread; each client has a bounded send queue
// that drops its oldest frame when full (a client that stops reading loses frames, nobody else
// waits), and clients that send malformed or oversized messages get an error status or are
// dropped. DDS-free: the main feeds it samples.
#pragma once

#include "berth/foxglove/protocol.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace berth::foxglove {

struct ServerOptions {
  std::string address = "127.0.0.1";
  int port = 8765;                            ///< 0: any free port (see Server::port())
  std::size_t max_clients = 32;               ///< further connections are refused
  std::size_t queue_frames = 64;              ///< per client; oldest messageData dropped beyond
  std::size_t queue_bytes = 16u << 20;        ///< per client; oldest messageData dropped beyond
  std::size_t max_message_bytes = 256u << 10; ///< client message limit: a larger one drops the client
  int idle_timeout_s = 10;                    ///< a client that answers no ping for this long is dropped
  std::string name = "berth_foxglove";
};

/// Counters since start (read from any thread).
struct ServerStats {
  std::uint64_t clients_now = 0, clients_total = 0, clients_dropped = 0, clients_refused = 0;
  std::uint64_t frames_sent = 0, frames_dropped = 0, bytes_sent = 0, bad_messages = 0;
  std::uint64_t samples_in = 0, samples_dropped = 0;  ///< publish() calls; dropped: I/O thread backlog
};

enum class AddressKind { kInvalid, kLoopback, kOther };
/// An IPv4/IPv6 address literal (no host names): loopback (127.0.0.0/8, ::1) or another one.
AddressKind classifyAddress(const std::string& address);

class Server {
 public:
  /// Binds and listens (throws std::runtime_error naming the address on failure); start() runs
  /// the I/O thread. `latched` channel ids: their last sample is sent to each new subscriber.
  Server(const ServerOptions& options, std::vector<Channel> channels, std::vector<std::uint32_t> latched);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void start();
  void stop();
  int port() const;
  /// Thread-safe, non-blocking. `cdr`: the sample with its encapsulation header.
  void publish(std::uint32_t channel_id, std::uint64_t receive_ns, std::shared_ptr<const std::vector<std::uint8_t>> cdr);
  ServerStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace berth::foxglove
