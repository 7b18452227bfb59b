#pragma once
// Undo/redo over snapshots of what the reader chose for the 3D view (TF, operator, camera, cuts).
// Snapshots rather than commands: every way of changing the view (editor, presets, mouse, menus)
// ends in a render request, which records the state if it differs from the last one recorded — so
// no change can forget to register itself, and a drag is one step (only its end is recorded).
// Standard library only.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace hdrvr::viewer {

template <class State>
class ViewHistory {
public:
    explicit ViewHistory(std::size_t limit = 200) : limit_(limit) {}

    // Records `s` as the newest state unless it equals the current one; a new state drops the redo
    // steps. Returns whether it was recorded.
    bool record(const State& s) {
        if (!states_.empty() && states_[current_] == s) return false;
        if (!states_.empty()) states_.resize(current_ + 1);
        states_.push_back(s);
        if (states_.size() > limit_) states_.erase(states_.begin());
        current_ = states_.size() - 1;
        return true;
    }
    bool canUndo() const { return !states_.empty() && current_ > 0; }
    bool canRedo() const { return !states_.empty() && current_ + 1 < states_.size(); }
    // The state to restore, or nothing at either end.
    std::optional<State> undo() {
        if (!canUndo()) return std::nullopt;
        return states_[--current_];
    }
    std::optional<State> redo() {
        if (!canRedo()) return std::nullopt;
        return states_[++current_];
    }
    void clear() {
        states_.clear();
        current_ = 0;
    }
    // Applies `f` to every recorded state (a display change rescales the TFs the history holds).
    template <class F>
    void transform(F&& f) {
        for (State& s : states_) f(s);
    }
    std::size_t size() const { return states_.size(); }

private:
    std::vector<State> states_;
    std::size_t current_ = 0;
    std::size_t limit_;
};

}  // namespace hdrvr::viewer
