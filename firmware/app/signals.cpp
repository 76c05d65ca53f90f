#include "firmware/app/signals.h"

#include <atomic>
#include <csignal>

namespace brdf::fw {
namespace {

std::atomic<Pipeline*> g_pipeline{nullptr};
static_assert(std::atomic<Pipeline*>::is_always_lock_free,
              "signal handlers need a lock-free pointer");

struct sigaction g_old_term, g_old_int, g_old_hup;

extern "C" void on_stop_signal(int) {
  if (Pipeline* p = g_pipeline.load(std::memory_order_acquire)) p->request_stop();
}

extern "C" void on_reload_signal(int) {
  if (Pipeline* p = g_pipeline.load(std::memory_order_acquire)) p->request_lut_reload_from_signal();
}

}  // namespace

SignalScope::SignalScope(Pipeline& pipeline) {
  g_pipeline.store(&pipeline, std::memory_order_release);
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sa.sa_handler = on_stop_signal;
  sigaction(SIGTERM, &sa, &g_old_term);
  sigaction(SIGINT, &sa, &g_old_int);
  sa.sa_handler = on_reload_signal;
  sigaction(SIGHUP, &sa, &g_old_hup);
}

SignalScope::~SignalScope() {
  sigaction(SIGTERM, &g_old_term, nullptr);
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGHUP, &g_old_hup, nullptr);
  g_pipeline.store(nullptr, std::memory_order_release);
}

}  // namespace brdf::fw
