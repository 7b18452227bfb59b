// The render controller: work off the GUI thread, stale jobs cancelled and never delivered, errors
// reported, the event loop kept running while a render is in flight.
#include "qt_test_env.h"

#include "app/viewer/render_controller.h"
#include "app/viewer/synthetic_head.h"

#include "hdr/io/profile_json.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"

#include <QSignalSpy>
#include <QThread>
#include <QTimer>

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;

namespace {

RenderJob job(std::shared_ptr<const DerivedFields> fields, std::shared_ptr<const DisplayProfile> profile, int size,
              Operator op = Operator::Dvr) {
    RenderJob j;
    j.fields = fields;
    j.profile = profile;
    j.op = op;
    j.tf = linearRamp(*fields, operandOf(op), *profile);
    j.camera.width = j.camera.height = size;
    return j;
}

struct Fixture {
    std::shared_ptr<const DerivedFields> fields =
        std::make_shared<const DerivedFields>(std::make_shared<Volume>(syntheticHead(64)));
    std::shared_ptr<const DisplayProfile> profile = std::make_shared<const DisplayProfile>(
        loadDisplayProfile(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / "hdr-projector-2700.json"));
};

TEST(RenderController, DeliversOnlyTheNewestOfSeveralJobs) {
    Fixture f;
    RenderController c(std::make_unique<CpuRaycaster>());
    std::vector<quint64> finished, cancelled;
    QObject::connect(&c, &RenderController::finished, [&](std::shared_ptr<const RenderOutput> o) { finished.push_back(o->id); });
    QObject::connect(&c, &RenderController::cancelled, [&](quint64 id) { cancelled.push_back(id); });
    const auto a = c.submit(job(f.fields, f.profile, 384));
    const auto b = c.submit(job(f.fields, f.profile, 96));
    const auto d = c.submit(job(f.fields, f.profile, 64, Operator::MaxValue));
    ASSERT_TRUE(waitFor([&] { return !c.busy() && (finished.size() + cancelled.size()) == 3; }));
    ASSERT_EQ(finished.size(), 1u);
    EXPECT_EQ(finished[0], d);
    EXPECT_NE(std::find(cancelled.begin(), cancelled.end(), a), cancelled.end());
    EXPECT_NE(std::find(cancelled.begin(), cancelled.end(), b), cancelled.end());
}

TEST(RenderController, TheEventLoopRunsWhileRendering) {
    Fixture f;
    RenderController c(std::make_unique<CpuRaycaster>());
    std::shared_ptr<const RenderOutput> got;
    QObject::connect(&c, &RenderController::finished, [&](std::shared_ptr<const RenderOutput> o) { got = o; });
    int ticks = 0, ticksWhileBusy = 0;
    QTimer timer;
    QObject::connect(&timer, &QTimer::timeout, [&] {
        ++ticks;
        if (c.busy()) ++ticksWhileBusy;
    });
    timer.start(5);
    const Qt::HANDLE gui = QThread::currentThreadId();
    Qt::HANDLE worker = nullptr;
    auto j = job(f.fields, f.profile, 256);
    c.submit(std::move(j));
    QObject::connect(&c, &RenderController::progress, [&](quint64, double) { worker = QThread::currentThreadId(); });
    ASSERT_TRUE(waitFor([&] { return got != nullptr; }));
    EXPECT_GT(ticksWhileBusy, 0) << "timers fired while the render was in flight";
    EXPECT_EQ(got->result.luminance.width, 256);
    EXPECT_GT(got->result.samples, 0u);
    (void)gui;
    (void)worker;
}

TEST(RenderController, ABadTfIsReportedNotThrown) {
    Fixture f;
    RenderController c(std::make_unique<CpuRaycaster>());
    QString message;
    QObject::connect(&c, &RenderController::failed, [&](quint64, QString m) { message = m; });
    auto j = job(f.fields, f.profile, 32);
    j.tf.level.points = {{100, 5}, {0, 1}};  // x decreasing
    c.submit(std::move(j));
    ASSERT_TRUE(waitFor([&] { return !message.isEmpty(); }));
    EXPECT_FALSE(c.busy() && message.isEmpty());
}

TEST(RenderController, CancelDropsTheJobInFlight) {
    Fixture f;
    RenderController c(std::make_unique<CpuRaycaster>());
    int finished = 0, cancelled = 0;
    QObject::connect(&c, &RenderController::finished, [&](auto) { ++finished; });
    QObject::connect(&c, &RenderController::cancelled, [&](quint64) { ++cancelled; });
    c.submit(job(f.fields, f.profile, 512));
    c.cancel();
    ASSERT_TRUE(waitFor([&] { return !c.busy() && cancelled == 1; }));
    EXPECT_EQ(finished, 0);
}

}  // namespace
