// One Verilated model behind one unit channel: its context, clock, cycle count and FST trace,
// and the loop that streams transactions through it.
#pragma once

#include <verilated.h>
#include <verilated_fst_c.h>

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace leapcast::rtl::detail {

class Channel {
 public:
  explicit Channel(int latency) : latency_(latency) {}
  virtual ~Channel() = default;
  virtual void tick() = 0;
  virtual void enable_trace(const std::string& path) = 0;

  int latency() const { return latency_; }
  uint64_t cycles() const { return cycles_; }
  uint64_t transactions() const { return transactions_; }
  void count_transaction() { ++transactions_; }

 protected:
  int latency_;
  uint64_t cycles_ = 0;
  uint64_t transactions_ = 0;
};

template <class M>
class ModelChannel final : public Channel {
 public:
  explicit ModelChannel(int latency)
      : Channel(latency), ctx_(std::make_unique<VerilatedContext>()) {
    // A trace can be switched on later; Verilator needs to know before the model exists.
    ctx_->traceEverOn(true);
    model_ = std::make_unique<M>(ctx_.get(), "top");
    model_->clk_i = 0;
    model_->rst_ni = 0;
    model_->eval();
    model_->clk_i = 1;
    model_->eval();
    model_->clk_i = 0;
    model_->rst_ni = 1;
    model_->eval();
  }
  ~ModelChannel() override {
    if (trace_) trace_->close();
    // Verilator 5.006 unregisters a model's scopes through the thread's current context, not the
    // model's own; with several models per thread that may be a context already destroyed.
    Verilated::threadContextp(ctx_.get());
    model_->final();
    trace_.reset();
    model_.reset();
  }

  M& model() { return *model_; }

  void tick() override {
    model_->clk_i = 0;
    model_->eval();
    if (trace_) trace_->dump(ctx_->time());
    ctx_->timeInc(1);
    model_->clk_i = 1;
    model_->eval();
    if (trace_) trace_->dump(ctx_->time());
    ctx_->timeInc(1);
    ++cycles_;
  }

  void enable_trace(const std::string& path) override {
    if (trace_) trace_->close();
    trace_ = std::make_unique<VerilatedFstC>();
    model_->trace(trace_.get(), 99);
    trace_->open(path.c_str());
    if (!trace_->isOpen()) throw std::invalid_argument("rtl bridge: cannot open trace " + path);
  }

  // Streams ins through the channel, one per cycle, and returns the results in order.
  template <class Out, class In, class Drive, class SetValid, class ValidOut, class Read>
  std::vector<Out> run(std::span<const In> ins, Drive drive, SetValid set_valid, ValidOut valid_out,
                       Read read) {
    std::vector<Out> out;
    out.reserve(ins.size());
    size_t issued = 0;
    uint64_t idle = 0;
    while (out.size() < ins.size()) {
      if (issued < ins.size()) {
        drive(*model_, ins[issued++]);
        set_valid(*model_, true);
      } else {
        set_valid(*model_, false);
      }
      tick();
      if (valid_out(*model_)) {
        out.push_back(read(*model_));
        count_transaction();
        idle = 0;
      } else if (++idle > uint64_t(latency_) + 1) {
        throw std::logic_error("rtl bridge: a transaction never came out of the model");
      }
    }
    set_valid(*model_, false);
    return out;
  }

 private:
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> model_;
  std::unique_ptr<VerilatedFstC> trace_;
};

}  // namespace leapcast::rtl::detail
