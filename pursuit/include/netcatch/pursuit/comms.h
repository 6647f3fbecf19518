// netcatch/pursuit/comms.h — the comms graph the pursuers' estimators talk over.
//
// Each pursuer broadcasts, at `comms.rate_hz` (or every estimation step), a message with what the
// cooperative estimators need from it: its latest bearing {g_j, p_j, t_measured} and its predicted
// state x^-_j (paper section IV-E: "each pursuer MAV acquires {g_j, p_j, x^-_j} from neighboring
// agents"). Every directed link (j -> i, i hears j) loses the message independently with
// probability `comms.loss_probability`; a message that survives arrives `comms.latency` later and
// is handed to the receiver by the first Receive() at or after its arrival time (possibly stale:
// the receiver knows t_sent and t_measured).
//
// Random draws: one uniform per link per broadcast, in a fixed order (senders by index, then their
// receivers by index), from the generator passed in; so the same seed gives the same losses.
//
// Counters: messages sent (one per link per broadcast), delivered, dropped, and bytes on the wire
// (EstimateMessage::kWireBytes each: the packed layout documented there).
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "netcatch/pursuit/estimation_config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

/// One broadcast of pursuer `sender`.
struct EstimateMessage {
  int sender = 0;
  double t_sent = 0.0;         // s
  Bearing bearing;             // sender's bearing: valid, t_measured, g_W (unit), p_W (camera position, m)
  bool prior_valid = false;    // sender's estimator is initialised
  Vec6 x_prior = Vec6::Zero();  // sender's predicted state x^-_j at t_sent [m; m/s]
  /// Packed wire size: int32 sender, uint8 flags (bearing valid, prior valid), float64 t_sent,
  /// t_measured, g (3), p (3), x^- (6) = 4 + 1 + 14 * 8 bytes.
  static constexpr int kWireBytes = 4 + 1 + 14 * 8;
};

/// Message traffic so far (totals over all links).
struct CommsStats {
  std::int64_t messages_sent = 0;       // link transmissions attempted
  std::int64_t messages_delivered = 0;  // handed to a receiver
  std::int64_t messages_dropped = 0;    // lost on the link
  std::int64_t bytes_sent = 0;          // messages_sent * kWireBytes
  std::int64_t bytes_delivered = 0;     // messages_delivered * kWireBytes
};

/// The neighbour lists of the graph: result[i] = pursuers whose messages i receives, in the order
/// the topology defines them. Throws ConfigError naming the comms key for a bad graph.
std::vector<std::vector<int>> BuildCommsGraph(const CommsParams& p, int n_pursuers);

/// The comms network: graph, broadcast schedule, in-flight messages, counters.
class CommsNetwork {
 public:
  CommsNetwork(const CommsParams& p, int n_pursuers);
  /// Broadcasts of every pursuer whose send time has come (outgoing[j] is pursuer j's message).
  void Broadcast(double t, const std::vector<EstimateMessage>& outgoing, std::mt19937_64& rng);
  /// Messages for pursuer i that have arrived by time t (removed from the network), oldest first.
  std::vector<EstimateMessage> Receive(int i, double t);
  /// The same into `out` (cleared first; its capacity is reused, no allocation in steady state).
  void Receive(int i, double t, std::vector<EstimateMessage>& out);
  const std::vector<std::vector<int>>& Neighbours() const { return heard_; }
  const CommsStats& Stats() const { return stats_; }

 private:
  struct InFlight {
    double arrival;
    EstimateMessage msg;
  };
  CommsParams p_;
  std::vector<std::vector<int>> heard_;      // heard_[i] = senders i hears
  std::vector<std::vector<int>> listeners_;  // listeners_[j] = receivers of j, ascending
  std::vector<double> next_send_;            // s, per sender
  std::vector<std::deque<InFlight>> inbox_;  // per receiver, by arrival (constant latency keeps order)
  CommsStats stats_;
};

}  // namespace netcatch::pursuit
