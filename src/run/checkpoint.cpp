// Checkpoint files (checkpoint.hpp).
#include "vedem/run/checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/integrator_json.hpp"

namespace vedem {

namespace {

using json = nlohmann::json;
const char* const kMagic = "vedem-checkpoint 1";

static_assert(sizeof(double) == 8, "checkpoints store IEEE 754 doubles");

bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

}  // namespace

void write_checkpoint_file(const std::string& path, const CheckpointFile& c) {
  if (!little_endian())
    throw Error("checkpoint " + path + ": only little-endian machines are supported");
  const TestCheckpoint& s = c.state;
  json h = json::array();
  for (const auto& p : s.history) h.push_back({p.t_s, p.value, p.strain, p.stress_Pa});
  const json j{{"item", c.item},
               {"test", s.test},
               {"t_s", s.t_s},
               {"next", s.next},
               {"scheduled", s.scheduled},
               {"history", h},
               {"ts", s.ts},
               {"reaction", s.reaction},
               {"drive", s.drive},
               {"counters", integrator_summary_to_json(s.counters)}};
  std::string out = std::string(kMagic) + "\n" + j.dump() + "\n";
  const std::uint64_t n = s.y.size();
  const std::size_t head = out.size();
  out.resize(head + 8 + 8 * n);
  std::memcpy(&out[head], &n, 8);
  if (n) std::memcpy(&out[head + 8], s.y.data(), 8 * n);
  io::write_file_atomic(path, out);
}

CheckpointFile read_checkpoint_file(const std::string& path) {
  // binary (the state's doubles): read as bytes, not as UTF-8 text
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("checkpoint " + path + ": cannot be opened");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error("checkpoint " + path + ": cannot be read");
  const std::string magic = std::string(kMagic) + "\n";
  if (text.compare(0, magic.size(), magic) != 0)
    throw Error("checkpoint " + path + ": not a vedem checkpoint (first line is not \"" + kMagic +
                "\")");
  const std::size_t eol = text.find('\n', magic.size());
  if (eol == std::string::npos)
    throw Error("checkpoint " + path + ": truncated (no end to its JSON line)");
  CheckpointFile c;
  try {
    const json j = json::parse(text.substr(magic.size(), eol - magic.size()));
    c.item = j.at("item").get<std::string>();
    TestCheckpoint& s = c.state;
    s.test = j.at("test").get<std::string>();
    s.t_s = j.at("t_s").get<double>();
    s.next = j.at("next").get<long>();
    s.scheduled = j.at("scheduled").get<bool>();
    for (const auto& p : j.at("history"))
      s.history.push_back({p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>(),
                           p.at(3).get<double>()});
    s.ts = j.at("ts").get<std::vector<double>>();
    s.reaction = j.at("reaction").get<std::vector<double>>();
    s.drive = j.at("drive").get<std::vector<double>>();
    s.counters = integrator_summary_from_json(j.at("counters"));
  } catch (const json::exception& e) {
    throw Error("checkpoint " + path + ": bad header: " + e.what());
  }
  const std::size_t head = eol + 1;
  std::uint64_t n = 0;
  if (text.size() < head + 8) throw Error("checkpoint " + path + ": truncated (no state size)");
  std::memcpy(&n, &text[head], 8);
  if (text.size() != head + 8 + 8 * n)
    throw Error("checkpoint " + path + ": holds " + std::to_string(text.size() - head - 8) +
                " state bytes, " + std::to_string(8 * n) + " expected for " + std::to_string(n) +
                " doubles");
  c.state.y.resize(n);
  if (n) std::memcpy(c.state.y.data(), &text[head + 8], 8 * n);
  return c;
}

}  // namespace vedem
