// The undo/redo history of view states: recording, the two ends, redo dropped by a new state, the
// size limit and transform.
#include "app/viewer/view_history.h"

#include <gtest/gtest.h>

using hdrvr::viewer::ViewHistory;

TEST(ViewHistory, UndoAndRedoWalkTheRecordedStates) {
    ViewHistory<int> h;
    EXPECT_FALSE(h.canUndo());
    EXPECT_FALSE(h.undo());
    EXPECT_TRUE(h.record(1));
    EXPECT_FALSE(h.canUndo()) << "one state: nothing to go back to";
    EXPECT_TRUE(h.record(2));
    EXPECT_FALSE(h.record(2)) << "the same state again is not a step";
    EXPECT_TRUE(h.record(3));
    EXPECT_EQ(h.undo(), 2);
    EXPECT_EQ(h.undo(), 1);
    EXPECT_FALSE(h.undo());
    EXPECT_EQ(h.redo(), 2);
    EXPECT_EQ(h.redo(), 3);
    EXPECT_FALSE(h.redo());
}

TEST(ViewHistory, ANewStateAfterUndoDropsTheRedoSteps) {
    ViewHistory<int> h;
    for (int s : {1, 2, 3}) h.record(s);
    EXPECT_EQ(h.undo(), 2);
    EXPECT_FALSE(h.record(2)) << "recording the restored state (its render request) is no step";
    EXPECT_TRUE(h.canRedo());
    EXPECT_TRUE(h.record(7));
    EXPECT_FALSE(h.canRedo());
    EXPECT_EQ(h.undo(), 2);
    EXPECT_EQ(h.undo(), 1);
}

TEST(ViewHistory, KeepsAtMostItsLimitAndTransformsEveryState) {
    ViewHistory<int> h(3);
    for (int s = 1; s <= 5; ++s) h.record(s);
    EXPECT_EQ(h.size(), 3u);
    h.transform([](int& s) { s *= 10; });
    EXPECT_EQ(h.undo(), 40);
    EXPECT_EQ(h.undo(), 30);
    EXPECT_FALSE(h.undo()) << "the oldest states went past the limit";
    h.clear();
    EXPECT_FALSE(h.canUndo());
    EXPECT_FALSE(h.canRedo());
}
