// The viewer's window: it shows 8-bit sRGB pixels one to one and reports input. SDL2 is behind
// this interface, in sdl_window.cpp alone (the one file of strata that includes a display
// library; it is linked into strata-view only).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace strata {

// Keys: printable characters as their ASCII code (letters lower case), the others below.
namespace keys {
inline constexpr int kTab = 9, kEscape = 27, kF12 = 0x1000, kUp = 0x1001, kDown = 0x1002,
                     kLeft = 0x1003, kRight = 0x1004, kOther = 0x1fff;
}

struct InputEvent {
  enum class Kind { Quit, Key, Press, Release, Move, Wheel };
  Kind kind = Kind::Quit;
  int key = 0;  // Kind::Key
  bool ctrl = false, shift = false;
  int x = 0, y = 0;                            // the pointer, in image pixels
  int dx = 0, dy = 0;                          // Kind::Move: the motion
  int button = 0;                              // Kind::Press, Release: 1 left, 2 middle, 3 right
  unsigned buttons = 0;                        // Kind::Move: held buttons, bit (button - 1)
  float wheel = 0;                             // Kind::Wheel: clicks, positive away from the user
  std::chrono::steady_clock::time_point time;  // when the input happened
};

class Window {
 public:
  // Throws InputError ("strata view: cannot open a window: …") when it cannot.
  Window(const std::string& title, int width, int height);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // The next event, waiting up to `timeoutMs` for one; false if none came.
  bool nextEvent(InputEvent& event, int timeoutMs);
  void setTitle(const std::string& title);
  // Shows width × height pixels of 3 bytes (R, G, B), row 0 at the top.
  void show(const std::vector<uint8_t>& rgb);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strata
