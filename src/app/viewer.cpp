#include "app/viewer.h"

#include "app/demo_scenes.h"
#include "app/new_scene.h"
#include "app/viewer_window.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/result_writer.h"
#include "io/scene.h"

#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace morphotex::app {

namespace {

Viewer* dropped_target = nullptr;

/// Set by every input callback: the render loop draws until ImGui has settled, then sleeps.
bool input_seen = false;

void on_drop(GLFWwindow*, int count, const char** paths) {
  input_seen = true;
  if (dropped_target && count > 0) dropped_target->drop(std::vector<std::string>(paths, paths + count));
}

void on_key(GLFWwindow*, int key, int, int action, int mods) {
  input_seen = true;
  if (dropped_target && action == GLFW_PRESS) dropped_target->key_pressed(key, mods);
}

/// Installed before ImGui's backend, which chains to them: they only note that something happened.
void note_input(GLFWwindow* window) {
  glfwSetCursorPosCallback(window, [](GLFWwindow*, double, double) { input_seen = true; });
  glfwSetMouseButtonCallback(window, [](GLFWwindow*, int, int, int) { input_seen = true; });
  glfwSetScrollCallback(window, [](GLFWwindow*, double, double) { input_seen = true; });
  glfwSetCharCallback(window, [](GLFWwindow*, unsigned int) { input_seen = true; });
  glfwSetCursorEnterCallback(window, [](GLFWwindow*, int) { input_seen = true; });
  glfwSetWindowFocusCallback(window, [](GLFWwindow*, int) { input_seen = true; });
  glfwSetWindowRefreshCallback(window, [](GLFWwindow*) { input_seen = true; });
  glfwSetFramebufferSizeCallback(window, [](GLFWwindow*, int, int) { input_seen = true; });
}

/// One frame that says what is being read, so that a large first scene does not open on a black window.
void show_loading_frame(GLFWwindow* window, const std::string& what) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(size.x / 2, size.y / 2), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::Begin("loading", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("Loading %s ...", fs::path(what).filename().string().c_str());
  ImGui::End();
  ImGui::Render();
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window, &fb_w, &fb_h);
  glViewport(0, 0, fb_w, fb_h);
  glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  glfwSwapBuffers(window);
}

/// The frame rate at which a running solve is shown when there is no input.
constexpr double kSolvingFps = 20;
/// While a long step runs, the status bar's "geodesics, 3 s" is redrawn this often.
constexpr double kProgressSeconds = 1.0;

} // namespace

int run_view(const ViewerOptions& options) {
  const bool scripted = !options.screenshot.empty();
  const auto [shot_w, shot_h] = options.screenshot_size;
  // A scene, or a mesh and a photo; checked before any window appears, for a clear error.
  std::vector<std::string> files{options.scene.empty() ? default_scene_path() : options.scene};
  if (!options.photo.empty()) files.push_back(options.photo);
  const OpenPlan plan = plan_open(files, "", "");
  if (!plan.error.empty()) throw InputError("view: " + plan.error);
  std::vector<std::string> inputs;
  if (!plan.scene.empty()) {
    const io::Scene scene = io::load_scene(plan.scene, false);
    files = {plan.scene};
    inputs = scene.input_files();
  } else {
    (void)new_scene(plan.mesh, plan.photo);
    files = {plan.mesh, plan.photo};
    inputs = files;
  }
  const std::string scene_path = files.front();
  // Every picture the capture will write, refused now if it would replace an input.
  const auto frame_path = [&](int k) {
    if (options.turntable <= 0) return options.screenshot;
    const fs::path p(options.screenshot);
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "_%03d", k);
    return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
  };
  if (scripted)
    for (int k = 0; k < std::max(1, options.turntable); ++k) io::check_output_file(frame_path(k), inputs);

  glfwSetErrorCallback([](int, const char* text) { std::fprintf(stderr, "morphotex: GLFW: %s\n", text); });
  if (!glfwInit())
    throw EnvironmentError("cannot open a window (no display?); run under Xvfb, e.g. xvfb-run -a morphotex view ... "
                           "--screenshot out.png");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  if (scripted) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(1600, 900, "morphotex", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw EnvironmentError("cannot create an OpenGL 3.3 window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);

  glfwSetKeyCallback(window, on_key); // before ImGui's backend, which chains it
  note_input(window);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  {
    // A narrow, translucent slider grab: the value's digits stay readable under it.
    ImGuiStyle& style = ImGui::GetStyle();
    style.GrabMinSize = 5;
    style.Colors[ImGuiCol_SliderGrab].w = 0.45f;
    style.Colors[ImGuiCol_SliderGrabActive].w = 0.6f;
  }
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int code = 0;
  // Leave a core to the render loop (Mesa's software renderer uses threads too).
  core::set_thread_count(std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1));
  if (!scripted) show_loading_frame(window, scene_path); // the first scene is read before the first frame
  {
    // The scripted capture solves by itself (solve_now): the worker stays paused, off the cores.
    Viewer viewer(window, files, available_demos(), {.deform = !options.no_deform, .auto_run = !scripted});
    if (scripted) {
      std::printf("scene: %s\n", scene_path.c_str());
      if (options.photo_in_front >= viewer.scene().photo_count())
        throw InputError("--photo " + std::to_string(options.photo_in_front) + ": the scene has " +
                         std::to_string(viewer.scene().photo_count()) + " photo(s), numbered from 0");
      if (options.solve) viewer.solve_now(viewer.params().iterations);
      if (options.photo_in_front > 0) viewer.set_active_photo(options.photo_in_front);
      if (options.no_fill) viewer.set_fill_shown(false);
      if (options.face_edges) viewer.set_fragment_edges(false);
      if (options.photo_regions) viewer.set_photo_regions_shown(true);
      const float aspect = float(shot_w) / float(shot_h);
      viewer.set_scripted_view(options.view, options.orbit_degrees, options.elevation_degrees, aspect);
      const int frames = std::max(1, options.turntable);
      if (options.turntable > 0) viewer.start_turntable(frames, aspect);
      for (int k = 0; k < frames; ++k) {
        const std::string path = frame_path(k);
        if (options.turntable > 0 && k > 0) viewer.camera().turn(float(2 * std::numbers::pi / frames));
        viewer.save_screenshot(path, shot_w, shot_h, options.transparent);
        std::printf("wrote %s\n", path.c_str());
      }
    } else {
      dropped_target = &viewer;
      glfwSetDropCallback(window, on_drop);
      // --benchmark-frames: first N frames while the solver runs without end, then N idle.
      const int bench = options.benchmark_frames;
      std::vector<double> busy_ms, idle_ms, upload_ms;
      // --benchmark-frames first lets the scene settle as a user sees it (the
      // render loop drawing, the worker solving to convergence), timed from the
      // first frame to the last step shown; then the endless run.
      bool settling = bench > 0;
      const auto settle_start = std::chrono::steady_clock::now();
      double settle_ms = 0;
      int settle_iterations = 0;
      // Idle is free: when nothing moved for a few frames the loop sleeps until
      // an event, or a step the worker publishes (glfwPostEmptyEvent wakes it).
      viewer.worker().set_on_publish([] { glfwPostEmptyEvent(); });
      auto frame_start = std::chrono::steady_clock::now();
      auto last_drawn = frame_start;
      int frame = 0;
      int busy_frames = 3; // frames to draw before sleeping: ImGui settles in a few
      while (!glfwWindowShouldClose(window)) { // the quit dialog clears the flag while edits are unsaved
        const auto status = viewer.worker().status();
        const bool solving = status.running || status.busy;
        bool quiet = false; // woken with no input (the timeout, or a step that was not taken)
        input_seen = false;
        const double since_drawn =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_drawn).count();
        if ((bench > 0 && !settling) || busy_frames > 0) {
          glfwPollEvents();
          if (busy_frames > 0) --busy_frames;
        } else if (solving) {
          // While the solver runs and nobody touches the window, a frame is drawn
          // for each new step (at most kSolvingFps) and otherwise once a second
          // for the status bar's progress: software rendering takes the cores
          // the solver needs (on 2 cores drawing flat out settled 2-4x slower
          // than the command line; at 476 k vertices a frame takes 200 ms).
          const auto due = [&] { return viewer.step_waiting() ? 1.0 / kSolvingFps : kProgressSeconds; };
          glfwWaitEventsTimeout(std::max(0.0, due() - since_drawn));
          quiet = !input_seen &&
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - last_drawn).count() < due();
        } else {
          // A safety net: input and new steps wake it at once; a load in the background is watched at 10 Hz.
          glfwWaitEventsTimeout(viewer.loading() ? 0.1 : 0.5);
          quiet = !input_seen && !viewer.loading();
        }
        if (input_seen) busy_frames = 3; // draw until ImGui has settled
        if (glfwGetWindowAttrib(window, GLFW_ICONIFIED)) {
          glfwWaitEventsTimeout(0.1);
          continue;
        }
        if (quiet && solving) continue; // a step published early: shown with the next frame
        if (viewer.poll_solver()) busy_frames = std::max(busy_frames, solving ? 0 : 1);
        else if (quiet) continue; // nothing changed: the last frame is still on screen
        last_drawn = std::chrono::steady_clock::now();
        // The status read before the wait may be stale: the last step can land while the loop sleeps.
        const auto now_status = viewer.worker().status();
        if (settling && !(now_status.running || now_status.busy) && viewer.worker().latest()) {
          settle_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - settle_start).count();
          settle_iterations = viewer.worker().status().iteration;
          settling = false;
          glfwSwapInterval(0);
          viewer.mutable_params().tolerance = 0;
          viewer.mutable_params().iterations = 1000000;
          viewer.worker().set_params(viewer.mutable_params());
          viewer.worker().run();
          frame_start = std::chrono::steady_clock::now();
        }
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        viewer.handle_shortcuts();
        viewer.build_ui();
        ImGui::Render();
        int fb_w = 0, fb_h = 0, win_w = 1, win_h = 1;
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        glfwGetWindowSize(window, &win_w, &win_h);
        glViewport(0, 0, fb_w, fb_h);
        glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        viewer.draw_3d(fb_w, fb_h, float(fb_w) / win_w, float(fb_h) / win_h);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        glfwSwapBuffers(window);
        if (bench > 0 && !settling) {
          glFinish();
          const auto now = std::chrono::steady_clock::now();
          const double ms = std::chrono::duration<double, std::milli>(now - frame_start).count();
          frame_start = now;
          ++frame;
          if (frame > 10 && frame <= 10 + bench) {
            busy_ms.push_back(ms);
            upload_ms.push_back(viewer.upload_ms());
          }
          if (frame == 10 + bench) viewer.worker().pause();
          if (frame > 20 + bench && frame <= 20 + 2 * bench) idle_ms.push_back(ms);
          if (frame == 20 + 2 * bench) break;
        }
      }
      if (bench > 0) {
        auto quantile = [](std::vector<double> v, double q) {
          std::sort(v.begin(), v.end());
          return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
        };
        std::printf("{\"frames\": %d, \"settle_ms\": %.0f, \"settle_iterations\": %d, \"solving_median_ms\": %.2f, "
                    "\"solving_p99_ms\": %.2f, \"idle_median_ms\": %.2f, \"idle_p99_ms\": %.2f, \"upload_ms\": %.2f, "
                    "\"steps\": %d}\n",
                    bench, settle_ms, settle_iterations, quantile(busy_ms, 0.5), quantile(busy_ms, 0.99),
                    quantile(idle_ms, 0.5), quantile(idle_ms, 0.99), quantile(upload_ms, 0.5),
                    viewer.worker().status().iteration);
      }
      dropped_target = nullptr;
    }
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return code;
}

} // namespace morphotex::app

