// SDL2's game-controller API, events only (SDL_INIT_GAMECONTROLLER: no video, no window), on the poll thread.
#include "gamepad_sdl.hpp"

#define SDL_MAIN_HANDLED  // vpsc-input-device has its own main(); SDL must not replace it (Windows)
#include <SDL.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "device_source.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::input {

namespace {

constexpr int kAxes = SDL_CONTROLLER_AXIS_MAX;
constexpr int kButtons = SDL_CONTROLLER_BUTTON_MAX;
static_assert(kAxes == 6, "the virtual pad's CSV has six axis columns");
static_assert(kButtons <= 64, "DeviceSnapshot::buttons holds 64 buttons");
constexpr const char* kVirtualName = "vpsc virtual gamepad";

std::vector<std::string> sdlAxisNames() {
  std::vector<std::string> names;
  for (int i = 0; i < kAxes; ++i) names.emplace_back(SDL_GameControllerGetStringForAxis(static_cast<SDL_GameControllerAxis>(i)));
  return names;
}
std::vector<std::string> sdlButtonNames() {
  std::vector<std::string> names;
  for (int i = 0; i < kButtons; ++i)
    names.emplace_back(SDL_GameControllerGetStringForButton(static_cast<SDL_GameControllerButton>(i)));
  return names;
}

/// An SDL axis value normalised: sticks to [-1, 1] (-32768 is a hair past -1), triggers (0..32767) to [0, 1].
double normalised(int axis, Sint16 value) {
  const double v = std::clamp(static_cast<double>(value) / 32767.0, -1.0, 1.0);
  const bool trigger = axis == SDL_CONTROLLER_AXIS_TRIGGERLEFT || axis == SDL_CONTROLLER_AXIS_TRIGGERRIGHT;
  return trigger ? std::max(0.0, v) : v;
}

/// A virtual pad's joystick axis value for a normalised one: SDL's game-controller layer reads a trigger off
/// the whole joystick axis (-32768 released .. 32767 fully pressed), a stick as -32767 .. 32767.
Sint16 raw(int axis, double normalised_value) {
  const bool trigger = axis == SDL_CONTROLLER_AXIS_TRIGGERLEFT || axis == SDL_CONTROLLER_AXIS_TRIGGERRIGHT;
  if (trigger) return static_cast<Sint16>(std::lround(-32768.0 + std::clamp(normalised_value, 0.0, 1.0) * 65535.0));
  return static_cast<Sint16>(std::lround(std::clamp(normalised_value, -1.0, 1.0) * 32767.0));
}

class SdlGamepad final : public DeviceSource {
 public:
  explicit SdlGamepad(const GamepadOptions& options) : options_(options) {
    if (!options.virtual_script.empty()) script_ = loadVirtualPadScript(options.virtual_script, sdlButtonNames());
    // A console program has no window with the focus: without this SDL drops a pad's events as "background".
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    SDL_SetMainReady();
    if (SDL_Init(SDL_INIT_GAMECONTROLLER) != 0) {
      throw std::runtime_error(std::string("SDL_Init(SDL_INIT_GAMECONTROLLER) failed: ") + SDL_GetError());
    }
    axis_names_ = sdlAxisNames();
    button_names_ = sdlButtonNames();
    snapshot_.axes.assign(kAxes, 0.0);
    start_ = std::chrono::steady_clock::now();
    if (!script_.empty()) attachVirtual();
  }
  ~SdlGamepad() override {
    if (controller_) SDL_GameControllerClose(controller_);
    if (virtual_joystick_) detachVirtual();
    SDL_Quit();
  }

  DeviceSnapshot poll(int wait_ms) override {
    snapshot_.pressed_since_last_poll = 0;
    // Set again by a REMOVED event read in this poll, even if the pad (or another) is back before it returns.
    snapshot_.lost_since_last_poll = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(0, wait_ms));
    bool got = false;
    for (;;) {
      got = playDueRows() || got;
      got = drain() || got;
      const auto now = std::chrono::steady_clock::now();
      if (got || now >= deadline) break;
      // Wait for an event, but not past the deadline nor the script's next row.
      auto until = deadline;
      if (next_row_ < script_.size()) until = std::min(until, rowTime(script_[next_row_]));
      const long ms = std::max<long>(
          0, static_cast<long>(std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count()));
      SDL_Event e;
      if (SDL_WaitEventTimeout(&e, static_cast<int>(std::min<long>(ms, 1000))) == 1) got = handle(e) || got;
    }
    return snapshot_;
  }

  const std::vector<std::string>& axisNames() const override { return axis_names_; }
  const std::vector<std::string>& buttonNames() const override { return button_names_; }
  std::string describe() const override {
    SDL_version v;
    SDL_GetVersion(&v);
    const std::string sdl = "SDL " + std::to_string(v.major) + "." + std::to_string(v.minor) + "." +
                            std::to_string(v.patch) + " game controller";
    if (!options_.virtual_script.empty()) return sdl + ", a virtual pad played from " + options_.virtual_script;
    return sdl + (options_.index >= 0 ? ", device index " + std::to_string(options_.index) : ", the first pad found");
  }

 private:
  std::chrono::steady_clock::time_point rowTime(const VirtualPadRow& r) const {
    return start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(r.t_s));
  }

  /// Applies every script row now due, each followed by its events, so that a press and a release in two
  /// rows due within one poll are two events (a press the hands must not lose), not one unchanged state.
  bool playDueRows() {
    bool got = false;
    const auto now = std::chrono::steady_clock::now();
    while (next_row_ < script_.size() && rowTime(script_[next_row_]) <= now) {
      const VirtualPadRow& r = script_[next_row_++];
      if (!r.connected) {
        if (virtual_joystick_) detachVirtual();
      } else {
        if (!virtual_joystick_) attachVirtual();
        for (int a = 0; a < kAxes; ++a) SDL_JoystickSetVirtualAxis(virtual_joystick_, a, raw(a, r.axes[a]));
        for (int b = 0; b < kButtons; ++b)
          SDL_JoystickSetVirtualButton(virtual_joystick_, b, ((r.buttons >> b) & 1u) ? SDL_PRESSED : SDL_RELEASED);
      }
      SDL_PumpEvents();
      got = drain() || got;
    }
    return got;
  }

  void attachVirtual() {
    SDL_VirtualJoystickDesc desc;
    SDL_zero(desc);
    desc.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    desc.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    desc.naxes = kAxes;
    desc.nbuttons = kButtons;
    desc.name = kVirtualName;
    const int index = SDL_JoystickAttachVirtualEx(&desc);
    if (index < 0) throw std::runtime_error(std::string("SDL_JoystickAttachVirtualEx failed: ") + SDL_GetError());
    // The virtual joystick's values are set through a joystick handle of its own (the controller opened on
    // the ADDED event shares it).
    virtual_joystick_ = SDL_JoystickOpen(index);
    if (!virtual_joystick_) throw std::runtime_error(std::string("SDL_JoystickOpen(virtual) failed: ") + SDL_GetError());
    // At rest until the script says otherwise (a joystick axis at 0 would be a half-pressed trigger).
    for (int a = 0; a < kAxes; ++a) SDL_JoystickSetVirtualAxis(virtual_joystick_, a, raw(a, 0.0));
  }

  void detachVirtual() {
    const SDL_JoystickID id = SDL_JoystickInstanceID(virtual_joystick_);
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      if (SDL_JoystickGetDeviceInstanceID(i) == id) {
        SDL_JoystickDetachVirtual(i);
        break;
      }
    }
    SDL_JoystickClose(virtual_joystick_);
    virtual_joystick_ = nullptr;
  }

  bool drain() {
    bool got = false;
    SDL_Event e;
    while (SDL_PollEvent(&e) == 1) got = handle(e) || got;
    return got;
  }

  /// One event; true if it concerned the pad in use (or a pad that became it).
  bool handle(const SDL_Event& e) {
    const auto now = std::chrono::steady_clock::now();
    switch (e.type) {
      case SDL_CONTROLLERDEVICEADDED:  // e.cdevice.which: a device index
        if (controller_ || !acceptable(e.cdevice.which)) return false;
        open(e.cdevice.which);
        if (!controller_) return false;
        break;
      case SDL_CONTROLLERDEVICEREMOVED:  // e.cdevice.which: an instance id
        if (!controller_ || e.cdevice.which != instance_) return false;
        SDL_GameControllerClose(controller_);
        controller_ = nullptr;
        snapshot_.connected = false;
        // A loss even if this very poll sees the pad back (its ADDED event is already queued): the hands
        // must release the clutch and want a fresh press, which `connected` alone cannot tell them.
        snapshot_.lost_since_last_poll = true;
        std::fill(snapshot_.axes.begin(), snapshot_.axes.end(), 0.0);
        snapshot_.buttons = 0;
        snapshot_.pressed_since_last_poll = 0;  // presses of the pad that is gone are not the next pad's
        snapshot_.device_name.clear();
        // Another game controller still plugged in takes over (its ADDED event was ignored while this one was
        // open); it is a new device to the hands all the same (the loss above: its clutch needs a fresh press).
        openAnotherConnected();
        break;
      case SDL_CONTROLLERAXISMOTION:
        if (!controller_ || e.caxis.which != instance_ || e.caxis.axis >= kAxes) return false;
        snapshot_.axes[e.caxis.axis] = normalised(e.caxis.axis, e.caxis.value);
        break;
      case SDL_CONTROLLERBUTTONDOWN:
      case SDL_CONTROLLERBUTTONUP: {
        if (!controller_ || e.cbutton.which != instance_ || e.cbutton.button >= kButtons) return false;
        const uint64_t bit = uint64_t{1} << e.cbutton.button;
        if (e.type == SDL_CONTROLLERBUTTONDOWN) {
          snapshot_.buttons |= bit;
          snapshot_.pressed_since_last_poll |= bit;  // counted even if it is released again before the poll ends
        } else {
          snapshot_.buttons &= ~bit;
        }
        break;
      }
      default:
        return false;
    }
    snapshot_.last_event_read = now;
    return true;
  }

  /// Opens the first acceptable game controller still connected, if any (after the pad in use went away).
  void openAnotherConnected() {
    for (int i = 0; i < SDL_NumJoysticks() && !controller_; ++i) {
      if (SDL_IsGameController(i) && acceptable(i)) open(i);
    }
  }

  bool acceptable(int device_index) const {
    if (!script_.empty()) return SDL_JoystickIsVirtual(device_index) == SDL_TRUE;  // only our scripted pad
    return options_.index < 0 || options_.index == device_index;
  }

  /// Opens the pad and takes its state as it is now: a button already held is held, not a press.
  void open(int device_index) {
    controller_ = SDL_GameControllerOpen(device_index);
    if (!controller_) return;  // gone again already: the next ADDED event tries again
    instance_ = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(controller_));
    // Events queued before the pad was opened describe the state read below (a virtual pad's first update).
    SDL_FlushEvents(SDL_CONTROLLERAXISMOTION, SDL_CONTROLLERBUTTONUP);
    snapshot_.connected = true;
    const char* name = SDL_GameControllerName(controller_);
    snapshot_.device_name = name ? name : "(unnamed game controller)";
    for (int a = 0; a < kAxes; ++a)
      snapshot_.axes[a] = normalised(a, SDL_GameControllerGetAxis(controller_, static_cast<SDL_GameControllerAxis>(a)));
    snapshot_.buttons = 0;
    for (int b = 0; b < kButtons; ++b) {
      if (SDL_GameControllerGetButton(controller_, static_cast<SDL_GameControllerButton>(b)))
        snapshot_.buttons |= uint64_t{1} << b;
    }
  }

  GamepadOptions options_;
  std::vector<VirtualPadRow> script_;
  size_t next_row_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::vector<std::string> axis_names_, button_names_;
  SDL_GameController* controller_ = nullptr;
  SDL_JoystickID instance_ = -1;
  SDL_Joystick* virtual_joystick_ = nullptr;
  DeviceSnapshot snapshot_;
};

}  // namespace

std::vector<VirtualPadRow> loadVirtualPadScript(const std::string& path, const std::vector<std::string>& button_names) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path + ": not a file (a directory); the virtual gamepad script is a CSV file");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the virtual gamepad script");
  const std::vector<std::string> columns = {"t_s",    "connected",   "leftx",        "lefty", "rightx",
                                            "righty", "lefttrigger", "righttrigger", "buttons"};
  std::string line;
  const bool got_header = static_cast<bool>(std::getline(in, line));
  // A script saved on Windows: CRLF line ends (stripped on every line, the header too) and a UTF-8 BOM.
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (!got_header || line != kVirtualPadHeader) {
    throw ConfigError(path + ":1: expected the header line '" + std::string(kVirtualPadHeader) + "'");
  }
  std::vector<VirtualPadRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (line.back() == ',') cells.emplace_back();
    const std::string where = path + ":" + std::to_string(line_no);
    if (cells.size() != columns.size()) {
      throw ConfigError(where + ": " + std::to_string(cells.size()) + " columns, expected " +
                        std::to_string(columns.size()) + " (" + kVirtualPadHeader + ")");
    }
    auto number = [&](size_t i, double lo, double hi) {
      // Plain decimal only ("0.5", "-1", "1e-3"): strtod alone would also take " 0.5", "0x1" and "inf".
      const bool decimal = !cells[i].empty() &&
                           cells[i].find_first_not_of("0123456789+-.eE") == std::string::npos &&
                           cells[i].find_first_of("0123456789") != std::string::npos;
      char* end = nullptr;
      const double v = decimal ? std::strtod(cells[i].c_str(), &end) : 0.0;
      if (!decimal || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
        std::ostringstream os;
        os << where << ": column " << columns[i] << ": expected a number in [" << lo << ", " << hi << "], got '"
           << cells[i] << "'";
        throw ConfigError(os.str());
      }
      return v;
    };
    VirtualPadRow r;
    r.t_s = number(0, 0.0, 1e6);
    if (!rows.empty() && r.t_s <= rows.back().t_s) {
      throw ConfigError(where + ": column t_s: must increase, got " + cells[0] + " after " +
                        std::to_string(rows.back().t_s));
    }
    if (cells[1] != "0" && cells[1] != "1") {
      throw ConfigError(where + ": column connected: expected 0 or 1, got '" + cells[1] + "'");
    }
    r.connected = cells[1] == "1";
    for (int a = 0; a < 6; ++a) r.axes[a] = number(2 + a, a >= 4 ? 0.0 : -1.0, 1.0);
    if (!cells[8].empty()) {
      std::stringstream bs(cells[8]);
      std::string name;
      while (std::getline(bs, name, '+')) {
        size_t i = 0;
        while (i < button_names.size() && button_names[i] != name) ++i;
        if (i == button_names.size()) {
          std::string valid;
          for (const std::string& n : button_names) valid += (valid.empty() ? "" : ", ") + n;
          throw ConfigError(where + ": column buttons: unknown button '" + name + "' (names joined by '+'); valid: " +
                            valid);
        }
        r.buttons |= 1ul << i;
      }
    }
    if (!r.connected && (r.buttons != 0 || std::any_of(r.axes, r.axes + 6, [](double v) { return v != 0.0; }))) {
      throw ConfigError(where + ": a detached pad (connected 0) has no axes or buttons: give them as 0 and ''");
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw ConfigError(path + ": no rows after the header");
  return rows;
}

std::unique_ptr<DeviceSource> openGamepad(const GamepadOptions& options) {
  return std::make_unique<SdlGamepad>(options);
}

}  // namespace vpsc::input
