// The comms graph and message transport of the estimation network. See comms.h.
#include "netcatch/pursuit/comms.h"

#include <algorithm>
#include <string>

namespace netcatch::pursuit {

void CommsParams::Validate() const {
  for (std::size_t i = 0; i < neighbours.size(); ++i)
    for (std::size_t a = 0; a < neighbours[i].size(); ++a) {
      const int j = neighbours[i][a];
      if (j == static_cast<int>(i))
        throw ConfigError("comms.neighbours", FormatValue(neighbours),
                          "list " + std::to_string(i) + " names pursuer " + std::to_string(i) +
                              " itself; list only the other pursuers it hears");
      for (std::size_t b = 0; b < a; ++b)
        if (neighbours[i][b] == j)
          throw ConfigError("comms.neighbours", FormatValue(neighbours),
                            "list " + std::to_string(i) + " names pursuer " + std::to_string(j) + " twice");
    }
  if (topology == "listed" && neighbours.empty())
    throw ConfigError("comms.neighbours", "[]", "must list the neighbours of every pursuer when topology is listed");
}

void CommsParams::ValidateFor(int n) const {
  Validate();
  if (topology != "listed") return;
  if (static_cast<int>(neighbours.size()) != n)
    throw ConfigError("comms.neighbours", FormatValue(neighbours),
                      "must hold one list per pursuer (" + std::to_string(n) + " lists, got " +
                          std::to_string(neighbours.size()) + ")");
  for (std::size_t i = 0; i < neighbours.size(); ++i)
    for (int j : neighbours[i])
      if (j < 0 || j >= n)
        throw ConfigError("comms.neighbours", FormatValue(neighbours),
                          "list " + std::to_string(i) + " names pursuer " + std::to_string(j) +
                              ", out of range [0, " + std::to_string(n - 1) + "]");
}

std::vector<std::vector<int>> BuildCommsGraph(const CommsParams& p, int n) {
  p.ValidateFor(n);
  std::vector<std::vector<int>> heard(n);
  if (p.topology == "listed") return p.neighbours;
  if (p.topology == "complete") {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (j != i) heard[i].push_back(j);
    return heard;
  }
  // ring: i+1, i-1, i+2, i-2, ... (mod n), k of them, capped at n - 1 distinct others.
  const int k = std::min(p.ring_neighbours, n - 1);
  for (int i = 0; i < n; ++i) {
    for (int step = 1; static_cast<int>(heard[i].size()) < k; ++step) {
      for (int sign : {+1, -1}) {
        const int j = ((i + sign * step) % n + n) % n;
        if (static_cast<int>(heard[i].size()) < k && j != i &&
            std::find(heard[i].begin(), heard[i].end(), j) == heard[i].end())
          heard[i].push_back(j);
      }
    }
  }
  return heard;
}

CommsNetwork::CommsNetwork(const CommsParams& p, int n)
    : p_(p), heard_(BuildCommsGraph(p, n)), listeners_(n), next_send_(n, -1e300), inbox_(n) {
  for (int i = 0; i < n; ++i)
    for (int j : heard_[i]) listeners_[j].push_back(i);
  for (auto& l : listeners_) std::sort(l.begin(), l.end());
}

void CommsNetwork::Broadcast(double t, const std::vector<EstimateMessage>& outgoing, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double period = p_.rate_hz > 0 ? 1.0 / p_.rate_hz : 0.0;
  constexpr double kEps = 1e-9;  // s, tolerance of the send schedule
  for (std::size_t j = 0; j < outgoing.size() && j < listeners_.size(); ++j) {
    if (period > 0) {
      if (t + kEps < next_send_[j]) continue;
      next_send_[j] = next_send_[j] < -1e299 ? t + period : next_send_[j] + period;
      if (next_send_[j] <= t + kEps) next_send_[j] = t + period;  // fell behind: resynchronise
    }
    for (int i : listeners_[j]) {
      ++stats_.messages_sent;
      stats_.bytes_sent += EstimateMessage::kWireBytes;
      if (u(rng) < p_.loss_probability) {
        ++stats_.messages_dropped;
        continue;
      }
      inbox_[i].push_back({t + p_.latency, outgoing[j]});
    }
  }
}

std::vector<EstimateMessage> CommsNetwork::Receive(int i, double t) {
  std::vector<EstimateMessage> out;
  Receive(i, t, out);
  return out;
}

void CommsNetwork::Receive(int i, double t, std::vector<EstimateMessage>& out) {
  out.clear();
  auto& q = inbox_[i];
  while (!q.empty() && q.front().arrival <= t + 1e-9) {
    out.push_back(q.front().msg);
    q.pop_front();
  }
  stats_.messages_delivered += static_cast<std::int64_t>(out.size());
  stats_.bytes_delivered += static_cast<std::int64_t>(out.size()) * EstimateMessage::kWireBytes;
}

}  // namespace netcatch::pursuit
