// Drops files onto an X11 window as a file manager does, through the XDND
// protocol (freedesktop.org's drag-and-drop, version 5): enter, position,
// drop, then hand the target the files as text/uri-list when it asks.
// xdotool moves and clicks but cannot drag files; the viewer's drop test uses this.
//   xdnd_drop WINDOW_ID X Y FILE...   (X, Y: root coordinates over the window)
#include <X11/Xatom.h>
#include <X11/Xlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool wait_for(Display* display, int type, Atom message, XEvent& event, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    while (XPending(display)) {
      XNextEvent(display, &event);
      if (event.type == type && (type != ClientMessage || event.xclient.message_type == message)) return true;
      if (event.type == SelectionRequest && type != SelectionRequest) {
        XPutBackEvent(display, &event); // the caller answers requests
        return false;
      }
    }
    struct timespec pause {0, 5'000'000};
    nanosleep(&pause, nullptr);
  }
  return false;
}

void send(Display* display, Window target, Atom type, long l0, long l1, long l2, long l3, long l4) {
  XEvent e{};
  e.xclient.type = ClientMessage;
  e.xclient.display = display;
  e.xclient.window = target;
  e.xclient.message_type = type;
  e.xclient.format = 32;
  e.xclient.data.l[0] = l0;
  e.xclient.data.l[1] = l1;
  e.xclient.data.l[2] = l2;
  e.xclient.data.l[3] = l3;
  e.xclient.data.l[4] = l4;
  XSendEvent(display, target, False, NoEventMask, &e);
  XFlush(display);
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: xdnd_drop WINDOW_ID X Y FILE...\n");
    return 2;
  }
  Display* display = XOpenDisplay(nullptr);
  if (!display) {
    std::fprintf(stderr, "xdnd_drop: no display\n");
    return 2;
  }
  const Window target = std::strtoul(argv[1], nullptr, 0);
  const int x = std::atoi(argv[2]), y = std::atoi(argv[3]);
  std::string uris;
  for (int k = 4; k < argc; ++k) uris += std::string("file://") + argv[k] + "\r\n";

  const Window source = XCreateSimpleWindow(display, DefaultRootWindow(display), 0, 0, 1, 1, 0, 0, 0);
  const Atom aware = XInternAtom(display, "XdndAware", False), selection = XInternAtom(display, "XdndSelection", False);
  const Atom enter = XInternAtom(display, "XdndEnter", False), position = XInternAtom(display, "XdndPosition", False);
  const Atom status = XInternAtom(display, "XdndStatus", False), drop = XInternAtom(display, "XdndDrop", False);
  const Atom finished = XInternAtom(display, "XdndFinished", False);
  const Atom copy = XInternAtom(display, "XdndActionCopy", False);
  const Atom uri_list = XInternAtom(display, "text/uri-list", False);

  // The target says it takes drops, and which protocol version.
  Atom type = None;
  int format = 0;
  unsigned long count = 0, left = 0;
  unsigned char* data = nullptr;
  if (XGetWindowProperty(display, target, aware, 0, 1, False, AnyPropertyType, &type, &format, &count, &left, &data) !=
          Success ||
      count == 0) {
    std::fprintf(stderr, "xdnd_drop: window 0x%lx does not take drops (no XdndAware)\n", target);
    return 1;
  }
  const long version = std::min<long>(5, *reinterpret_cast<Atom*>(data));
  XFree(data);

  XSetSelectionOwner(display, selection, source, CurrentTime);
  send(display, target, enter, long(source), version << 24, long(uri_list), 0, 0);
  send(display, target, position, long(source), 0, (long(x) << 16) | long(y), CurrentTime, long(copy));
  XEvent event;
  if (!wait_for(display, ClientMessage, status, event, 5) || !(event.xclient.data.l[1] & 1)) {
    std::fprintf(stderr, "xdnd_drop: the window refused the drop at (%d, %d)\n", x, y);
    return 1;
  }
  send(display, target, drop, long(source), 0, CurrentTime, 0, 0);
  // The target asks for the data, then says it is done.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  bool given = false;
  while (std::chrono::steady_clock::now() < end) {
    if (XPending(display)) {
      XNextEvent(display, &event);
      if (event.type == SelectionRequest) {
        const XSelectionRequestEvent& r = event.xselectionrequest;
        XEvent reply{};
        reply.xselection.type = SelectionNotify;
        reply.xselection.display = display;
        reply.xselection.requestor = r.requestor;
        reply.xselection.selection = r.selection;
        reply.xselection.target = r.target;
        reply.xselection.time = r.time;
        reply.xselection.property = None;
        if (r.target == uri_list) {
          XChangeProperty(display, r.requestor, r.property, uri_list, 8, PropModeReplace,
                          reinterpret_cast<const unsigned char*>(uris.data()), int(uris.size()));
          reply.xselection.property = r.property;
          given = true;
        }
        XSendEvent(display, r.requestor, False, NoEventMask, &reply);
        XFlush(display);
      } else if (event.type == ClientMessage && event.xclient.message_type == finished) {
        XCloseDisplay(display);
        return given ? 0 : 1;
      }
    } else {
      struct timespec pause {0, 5'000'000};
      nanosleep(&pause, nullptr);
    }
  }
  std::fprintf(stderr, "xdnd_drop: the window did not finish the drop%s\n", given ? "" : " (it never asked for the files)");
  XCloseDisplay(display);
  return 1;
}
