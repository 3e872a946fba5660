// SDL2 behind window.h. The window's own surface is written in software (no GPU: it runs the same
// under Xvfb), one image pixel a window pixel.
#include <SDL2/SDL.h>

#include "strata/core/error.h"
#include "strata/view/window.h"

namespace strata {

struct Window::Impl {
  SDL_Window* window = nullptr;
  int width = 0, height = 0;
};

Window::Window(const std::string& title, int width, int height) : impl_(std::make_unique<Impl>()) {
  // strata's own SIGINT handling (cli/signals.h) decides what Ctrl-C does, not SDL's quit event.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  if (SDL_Init(SDL_INIT_VIDEO) != 0)
    throw InputError("strata view", "", std::string("cannot open a window: ") + SDL_GetError());
  impl_->width = width;
  impl_->height = height;
  impl_->window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                                   width, height, 0);
  if (!impl_->window) {
    const std::string why = SDL_GetError();
    SDL_Quit();
    throw InputError("strata view", "", "cannot open a window: " + why);
  }
}

Window::~Window() {
  SDL_DestroyWindow(impl_->window);
  SDL_Quit();
}

namespace {

int keyOf(SDL_Keycode k) {
  switch (k) {
    case SDLK_TAB:
      return keys::kTab;
    case SDLK_ESCAPE:
      return keys::kEscape;
    case SDLK_F12:
      return keys::kF12;
    case SDLK_UP:
      return keys::kUp;
    case SDLK_DOWN:
      return keys::kDown;
    case SDLK_LEFT:
      return keys::kLeft;
    case SDLK_RIGHT:
      return keys::kRight;
    case SDLK_KP_PLUS:
      return '+';
    case SDLK_KP_MINUS:
      return '-';
    default:
      return k >= 32 && k < 127 ? int(k) : keys::kOther;
  }
}

}  // namespace

bool Window::nextEvent(InputEvent& out, int timeoutMs) {
  SDL_Event e;
  while (SDL_WaitEventTimeout(&e, timeoutMs)) {
    // SDL stamps events in milliseconds since it started; the clock's now is the same moment.
    const auto now = std::chrono::steady_clock::now();
    const Uint32 ticks = SDL_GetTicks();
    out = InputEvent{};
    out.time = now - std::chrono::milliseconds(
                         ticks >= e.common.timestamp ? ticks - e.common.timestamp : 0);
    const SDL_Keymod mod = SDL_GetModState();
    out.ctrl = mod & KMOD_CTRL;
    out.shift = mod & KMOD_SHIFT;
    switch (e.type) {
      case SDL_QUIT:
        out.kind = InputEvent::Kind::Quit;
        return true;
      case SDL_KEYDOWN:
        out.kind = InputEvent::Kind::Key;
        out.key = keyOf(e.key.keysym.sym);
        // '+' is shift-'=' on most layouts.
        if (out.key == '=' && out.shift) out.key = '+';
        return true;
      case SDL_MOUSEBUTTONDOWN:
      case SDL_MOUSEBUTTONUP:
        out.kind =
            e.type == SDL_MOUSEBUTTONDOWN ? InputEvent::Kind::Press : InputEvent::Kind::Release;
        out.button = e.button.button;
        out.x = e.button.x;
        out.y = e.button.y;
        return true;
      case SDL_MOUSEMOTION:
        out.kind = InputEvent::Kind::Move;
        out.x = e.motion.x;
        out.y = e.motion.y;
        out.dx = e.motion.xrel;
        out.dy = e.motion.yrel;
        out.buttons = e.motion.state;  // SDL_BUTTON(b) is bit b − 1, as InputEvent's
        return true;
      case SDL_MOUSEWHEEL:
        out.kind = InputEvent::Kind::Wheel;
        out.wheel = e.wheel.preciseY;
        return true;
      case SDL_WINDOWEVENT:
        if (e.window.event == SDL_WINDOWEVENT_EXPOSED) SDL_UpdateWindowSurface(impl_->window);
        break;
      default:
        break;
    }
    timeoutMs = 0;  // an event we ignore: report one already queued, but wait no longer
  }
  return false;
}

void Window::setTitle(const std::string& title) {
  SDL_SetWindowTitle(impl_->window, title.c_str());
}

void Window::show(const std::vector<uint8_t>& rgb) {
  SDL_Surface* target = SDL_GetWindowSurface(impl_->window);
  SDL_Surface* source = SDL_CreateRGBSurfaceWithFormatFrom(const_cast<uint8_t*>(rgb.data()),
                                                           impl_->width, impl_->height, 24,
                                                           impl_->width * 3, SDL_PIXELFORMAT_RGB24);
  if (target && source) {
    SDL_BlitSurface(source, nullptr, target, nullptr);
    SDL_UpdateWindowSurface(impl_->window);
  }
  SDL_FreeSurface(source);
}

}  // namespace strata
