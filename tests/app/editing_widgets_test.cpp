// The editing toolkit's two widgets driven with real mouse and key events on a shown widget:
// the bar graph (paint drags, snapping, one gesture per drag, Esc, resampling, presets saved and
// listed back) and the curve editor (key drags snapped and clamped, insert on the curve through
// FloatTrack::evaluate, delete, the ease handle, zoom and pan, the spin boxes). Screenshots of
// both go to <build>/test-artifacts/widget-bargraph.png and widget-curve.png.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMenu>
#include <QTest>
#include <QToolButton>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>

#include "app/editing/bar_graph_editor.h"
#include "app/editing/curve_editor.h"
#include "app_test.h"

namespace tl {

namespace fs = std::filesystem;
using app::editing::BarGraphEditor;
using app::editing::BarPreset;
using app::editing::CurveEditor;
using app::editing::CurveKey;

namespace {

fs::path artifactDir() {
    fs::path d = fs::path(TL_BINARY_DIR) / "test-artifacts";
    fs::create_directories(d);
    return d;
}

// A mouse event at a sub-pixel position, with the buttons held (QTest::mouseMove holds none).
void sendMouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button, Qt::MouseButtons buttons,
               Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, mods);
    QApplication::sendEvent(w, &e);
}
void dragTo(QWidget* w, QPointF pos, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    sendMouse(w, QEvent::MouseMove, pos, Qt::NoButton, Qt::LeftButton, mods);
}
void sendWheel(QWidget* w, QPointF pos, int angle, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QWheelEvent e(pos, w->mapToGlobal(pos), QPoint(), QPoint(0, angle), Qt::NoButton, mods, Qt::NoScrollPhase, false);
    QApplication::sendEvent(w, &e);
}

QAction* findAction(QMenu& menu, const QString& text) {
    for (QAction* a : menu.actions())
        if (a->text() == text) return a;
    return nullptr;
}

// Counts the gesture signals of either widget.
struct Gestures {
    int edits = 0, finished = 0, cancelled = 0;
    template <class W, class Edited>
    void watch(W* w, Edited edited) {
        QObject::connect(w, edited, [this] { ++edits; });
        QObject::connect(w, &W::gestureFinished, [this] { ++finished; });
        QObject::connect(w, &W::gestureCancelled, [this] { ++cancelled; });
    }
};

std::unique_ptr<BarGraphEditor> shownBars(int n, float value) {
    auto w = std::make_unique<BarGraphEditor>();
    w->resize(480, 220);
    w->setValues(std::vector<float>(n, value));
    w->show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(w.get()));
    return w;
}

}  // namespace

TEST(BarGraphEditor, AFastDragPaintsEveryBarItCrossesWithTheInterpolatedValue) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(12, 0.1f);
    Gestures g;
    g.watch(w.get(), &BarGraphEditor::valuesEdited);
    QTest::mousePress(w.get(), Qt::LeftButton, {}, w->barPoint(2, 0.25).toPoint());
    dragTo(w.get(), w->barPoint(9, 0.75));  // one event: bars 3..8 are passed over, not visited
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, w->barPoint(9, 0.75).toPoint());
    const std::vector<float>& v = w->values();
    ASSERT_EQ(v.size(), 12u);
    for (int j = 2; j <= 9; ++j) EXPECT_NEAR(v[j], 0.25 + 0.5 * (j - 2) / 7.0, 0.02) << "bar " << j;
    for (int j : {0, 1, 10, 11}) EXPECT_EQ(v[j], 0.1f) << "bar " << j;
    EXPECT_GE(g.edits, 1);
    EXPECT_EQ(g.finished, 1);
    EXPECT_EQ(g.cancelled, 0);
}

TEST(BarGraphEditor, APressSetsTheBarToTheCursorHeightSnappingAtBottomAndTop) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(8, 0.5f);
    const QRectF r = w->plotRect();
    Gestures g;
    g.watch(w.get(), &BarGraphEditor::valuesEdited);
    auto click = [&](int bar, double y) {
        QTest::mouseClick(w.get(), Qt::LeftButton, {}, QPoint(int(w->barPoint(bar, 0).x()), int(std::round(y))));
    };
    click(0, r.bottom() - 1.0);             // within 2 px of the bottom: exactly 0
    click(1, r.top() + 1.0);                // within 2 px of the top: exactly 1
    click(2, 3.0);                          // above the plot: clamped to 1
    click(3, r.bottom() - 0.3 * r.height());  // 0.3 of the height
    EXPECT_EQ(w->values()[0], 0.0f);
    EXPECT_EQ(w->values()[1], 1.0f);
    EXPECT_EQ(w->values()[2], 1.0f);
    EXPECT_NEAR(w->values()[3], 0.3, 1.0 / r.height());
    EXPECT_EQ(w->values()[4], 0.5f);
    EXPECT_EQ(g.finished, 4);  // one gesture per click
    EXPECT_GE(w->minimumSizeHint().width(), 240);
    EXPECT_GE(w->minimumSizeHint().height(), 120);
}

TEST(BarGraphEditor, EscapeDuringADragRestoresTheValuesExactly) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(10, 0.0f);
    const std::vector<float> before = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f, 0.9f, 1.0f};
    w->setValues(before);
    Gestures g;
    std::vector<float> lastEdit;
    g.watch(w.get(), &BarGraphEditor::valuesEdited);
    QObject::connect(w.get(), &BarGraphEditor::valuesEdited, [&](const std::vector<float>& v) { lastEdit = v; });
    QTest::mousePress(w.get(), Qt::LeftButton, {}, w->barPoint(1, 0.9).toPoint());
    dragTo(w.get(), w->barPoint(7, 0.05));
    ASSERT_NE(w->values(), before);
    QTest::keyClick(w.get(), Qt::Key_Escape);
    EXPECT_EQ(w->values(), before);
    EXPECT_EQ(lastEdit, before);
    EXPECT_EQ(g.cancelled, 1);
    // The rest of the cancelled drag edits nothing.
    dragTo(w.get(), w->barPoint(3, 0.5));
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, w->barPoint(3, 0.5).toPoint());
    EXPECT_EQ(w->values(), before);
    EXPECT_EQ(g.finished, 0);
}

TEST(BarGraphEditor, SetBarCountResamplesLinearlyOverBarCentres) {
    SKIP_WITHOUT_DISPLAY();
    BarGraphEditor w;
    w.setValues({0.0f, 1.0f});
    w.setBarCount(4);  // centres at -0.25, 0.25, 0.75, 1.25 in the old bars' centres
    ASSERT_EQ(w.barCount(), 4);
    EXPECT_FLOAT_EQ(w.values()[0], 0.0f);
    EXPECT_FLOAT_EQ(w.values()[1], 0.25f);
    EXPECT_FLOAT_EQ(w.values()[2], 0.75f);
    EXPECT_FLOAT_EQ(w.values()[3], 1.0f);
    const std::vector<float> four = w.values();
    w.setBarCount(4);
    EXPECT_EQ(w.values(), four);
    w.setBarCount(1);
    EXPECT_FLOAT_EQ(w.values()[0], 0.5f);
    w.setBarCount(0);
    EXPECT_EQ(w.barCount(), 1);
    w.setBarCount(100000);
    EXPECT_EQ(w.barCount(), BarGraphEditor::kMaxBars);
    w.setValues({2.0f, -1.0f, NAN});
    EXPECT_EQ(w.values(), (std::vector<float>{1.0f, 0.0f, 0.0f}));
}

TEST(BarGraphEditor, TheCallersPresetAppliesResampledAsOneGesture) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(8, 1.0f);
    int askedFor = 0;
    w->setPresetProvider([&](int n) {
        askedFor = n;
        return std::vector<BarPreset>{{"Ramp", "Rises from 0 to 1", {0.0f, 1.0f / 3, 2.0f / 3, 1.0f}},
                                      {"Flat", "All ones", {1.0f}}};
    });
    Gestures g;
    g.watch(w.get(), &BarGraphEditor::valuesEdited);
    // Through the tool button's own menu, as a click on it would fill it.
    auto* button = w->findChild<QToolButton*>("presetsButton");
    ASSERT_NE(button, nullptr);
    ASSERT_NE(button->menu(), nullptr);
    emit button->menu()->aboutToShow();
    EXPECT_EQ(askedFor, 8);
    QAction* ramp = findAction(*button->menu(), "Ramp");
    ASSERT_NE(ramp, nullptr);
    EXPECT_EQ(ramp->toolTip(), "Rises from 0 to 1");
    ASSERT_NE(findAction(*button->menu(), "Save as preset…"), nullptr);
    ASSERT_NE(findAction(*button->menu(), "Bar count…"), nullptr);
    ramp->trigger();
    EXPECT_EQ(w->values(), BarGraphEditor::resample({0.0f, 1.0f / 3, 2.0f / 3, 1.0f}, 8));
    EXPECT_EQ(g.edits, 1);
    EXPECT_EQ(g.finished, 1);

    // "Bar count…" through its (replaced) dialog: one gesture too.
    w->askBarCount = [](int current) { return current + 4; };
    QMenu menu;
    w->fillPresetMenu(&menu);
    findAction(menu, "Bar count…")->trigger();
    EXPECT_EQ(w->barCount(), 12);
    EXPECT_EQ(g.finished, 2);
}

TEST(BarGraphEditor, SaveAsPresetWritesASlugNamedFileThatIsListedBack) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(6, 0.0f);
    w->setPresetKind(QString("Test Kind %1").arg(::getpid()));
    const QString folder = w->presetFolder();
    QDir(folder).removeRecursively();
    const std::vector<float> values = {0.0f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f};
    w->setValues(values);

    QString error;
    EXPECT_FALSE(w->savePreset("   ", &error));
    EXPECT_FALSE(error.isEmpty());
    QString shown;
    w->showError = [&](const QString& m) { shown = m; };
    w->askPresetName = [] { return QString("My / Ramp: ../Up"); };
    {
        QMenu menu;
        w->fillPresetMenu(&menu);
        findAction(menu, "Save as preset…")->trigger();
    }
    EXPECT_TRUE(shown.isEmpty()) << shown.toStdString();
    EXPECT_TRUE(folder.endsWith(QString("/presets/test-kind-%1").arg(::getpid()))) << folder.toStdString();
    const QString file = folder + "/my-ramp-up.json";
    ASSERT_TRUE(QFile::exists(file)) << file.toStdString();
    QFile f(file);
    ASSERT_TRUE(f.open(QIODevice::ReadOnly));
    const QJsonObject root = QJsonDocument::fromJson(f.readAll()).object();
    EXPECT_EQ(root["name"].toString(), "My / Ramp: ../Up");
    ASSERT_EQ(root["values"].toArray().size(), 6);
    EXPECT_DOUBLE_EQ(root["values"].toArray()[2].toDouble(), 0.4);

    // Malformed files beside it are skipped.
    for (const auto& [name, text] : {std::pair{"bad-json.json", "{ nope"}, std::pair{"no-name.json", "{\"values\": [1]}"},
                                     std::pair{"bad-value.json", "{\"name\": \"x\", \"values\": [\"a\"]}"}}) {
        QFile bad(folder + "/" + name);
        ASSERT_TRUE(bad.open(QIODevice::WriteOnly));
        bad.write(text);
    }
    const std::vector<BarPreset> saved = w->savedPresets();
    ASSERT_EQ(saved.size(), 1u);
    EXPECT_EQ(saved[0].label, "My / Ramp: ../Up");
    ASSERT_EQ(saved[0].values.size(), 6u);
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_NEAR(saved[0].values[i], values[i], 1e-6);

    // Listed in the menu, and applied from there.
    w->setValues(std::vector<float>(6, 1.0f));
    Gestures g;
    g.watch(w.get(), &BarGraphEditor::valuesEdited);
    QMenu menu;
    w->fillPresetMenu(&menu);
    QAction* a = findAction(menu, "My / Ramp: ../Up");
    ASSERT_NE(a, nullptr);
    a->trigger();
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_NEAR(w->values()[i], values[i], 1e-6);
    EXPECT_EQ(g.finished, 1);
    QDir(folder).removeRecursively();
}

TEST(BarGraphEditor, Screenshot) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownBars(16, 0.0f);
    w->resize(520, 200);
    std::vector<float> v(16);
    for (int i = 0; i < 16; ++i) v[i] = float(0.5 - 0.5 * std::cos(2 * std::numbers::pi * (i + 0.5) / 16));  // a Hann window
    v[0] = 0.0f;
    w->setValues(v);
    QTest::mouseMove(w.get(), w->barPoint(5, 0.1).toPoint());
    QTest::qWait(50);
    ASSERT_TRUE(w->grab().save(QString::fromStdString((artifactDir() / "widget-bargraph.png").string())));
}

namespace {

std::unique_ptr<CurveEditor> shownCurve() {
    auto w = std::make_unique<CurveEditor>();
    w->resize(640, 300);
    w->setFrameRange(0, 100);
    w->setValueRange(0, 1);
    w->setKeys({{0, 0.0f, Interp::Linear}, {40, 1.0f, Interp::Smooth}, {80, 0.2f, Interp::Linear}, {100, 0.5f}});
    w->show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(w.get()));
    return w;
}

// How much value one pixel is, vertically.
double valuePerPixel(const CurveEditor& w) {
    return std::abs(w.widgetToValue({0, 0}).y() - w.widgetToValue({0, 1}).y());
}

}  // namespace

TEST(CurveEditor, AKeyDragSnapsToAWholeFrameAndFollowsTheCursorInValue) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    Gestures g;
    g.watch(w.get(), &CurveEditor::keysEdited);
    const QPoint press = w->keyToWidget(1).toPoint();
    QTest::mousePress(w.get(), Qt::LeftButton, {}, press);
    EXPECT_EQ(w->selectedKey(), 1);
    // The key moves by what the cursor moves: aim it at (52.3, 0.6).
    const QPointF grab = w->keyToWidget(1) - QPointF(press);
    dragTo(w.get(), w->valueToWidget(30.0, 0.8) - grab);
    dragTo(w.get(), w->valueToWidget(52.3, 0.6) - grab);
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, (w->valueToWidget(52.3, 0.6) - grab).toPoint());
    ASSERT_EQ(w->keys().size(), 4u);
    EXPECT_EQ(w->keys()[1].time, 52.0);
    EXPECT_NEAR(w->keys()[1].value, 0.6, 0.5 * valuePerPixel(*w));
    EXPECT_EQ(g.edits, 2);
    EXPECT_EQ(g.finished, 1);
    EXPECT_EQ(w->findChild<QDoubleSpinBox*>("keyFrameBox")->value(), 52.0);

    // Shift: the time follows the cursor between frames.
    const QPoint press2 = w->keyToWidget(1).toPoint();
    QTest::mousePress(w.get(), Qt::LeftButton, {}, press2);
    const QPointF grab2 = w->keyToWidget(1) - QPointF(press2);
    dragTo(w.get(), w->valueToWidget(47.5, 0.6) - grab2, Qt::ShiftModifier);
    QTest::mouseRelease(w.get(), Qt::LeftButton, Qt::ShiftModifier, (w->valueToWidget(47.5, 0.6) - grab2).toPoint());
    const double framePerPixel = w->widgetToValue({1, 0}).x() - w->widgetToValue({0, 0}).x();
    EXPECT_NEAR(w->keys()[1].time, 47.5, 1e-9 + 0.01 * framePerPixel);
    EXPECT_EQ(g.finished, 2);
}

TEST(CurveEditor, AKeyDragIsClampedStrictlyBetweenItsNeighbours) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    const QPoint press = w->keyToWidget(1).toPoint();
    QTest::mousePress(w.get(), Qt::LeftButton, {}, press);
    dragTo(w.get(), w->valueToWidget(97, 0.5));  // past key 2 at frame 80
    EXPECT_EQ(w->keys()[1].time, 79.0);
    dragTo(w.get(), w->valueToWidget(97, 0.5), Qt::ShiftModifier);
    EXPECT_LT(w->keys()[1].time, 80.0);
    EXPECT_GT(w->keys()[1].time, 79.99);
    dragTo(w.get(), w->valueToWidget(-20, 0.5));  // past key 0 at frame 0
    EXPECT_EQ(w->keys()[1].time, 1.0);
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, w->valueToWidget(-20, 0.5).toPoint());
    ASSERT_EQ(w->keys().size(), 4u);
    EXPECT_EQ(w->keys()[0].time, 0.0);
    EXPECT_EQ(w->keys()[2].time, 80.0);
}

TEST(CurveEditor, EscapeDuringAKeyDragRestoresTheKeys) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    const std::vector<CurveKey> before = w->keys();
    Gestures g;
    g.watch(w.get(), &CurveEditor::keysEdited);
    QTest::mousePress(w.get(), Qt::LeftButton, {}, w->keyToWidget(2).toPoint());
    dragTo(w.get(), w->valueToWidget(60, 0.9));
    ASSERT_NE(w->keys(), before);
    QTest::keyClick(w.get(), Qt::Key_Escape);
    EXPECT_EQ(w->keys(), before);
    EXPECT_EQ(g.cancelled, 1);
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, w->valueToWidget(60, 0.9).toPoint());
    EXPECT_EQ(w->keys(), before);
    EXPECT_EQ(g.finished, 0);
}

TEST(CurveEditor, DoubleClickInsertsAKeyOnTheCurveAtThatFrame) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    const FloatTrack before = w->track();
    Gestures g;
    g.watch(w.get(), &CurveEditor::keysEdited);
    // Frame 60 lies in the smooth interval 40 → 80; click well off the curve.
    QTest::mouseDClick(w.get(), Qt::LeftButton, {}, w->valueToWidget(60, 0.05).toPoint());
    ASSERT_EQ(w->keys().size(), 5u);
    EXPECT_EQ(w->keys()[2].time, 60.0);
    EXPECT_EQ(w->keys()[2].value, before.evaluate(60.0));
    EXPECT_EQ(w->keys()[2].interp, Interp::Smooth);
    EXPECT_EQ(w->selectedKey(), 2);
    EXPECT_EQ(g.finished, 1);
}

TEST(CurveEditor, DeleteRemovesTheSelectedKeyButNeverTheLast) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    QTest::mouseClick(w.get(), Qt::LeftButton, {}, w->keyToWidget(1).toPoint());
    ASSERT_EQ(w->selectedKey(), 1);
    QTest::keyClick(w.get(), Qt::Key_Delete);
    ASSERT_EQ(w->keys().size(), 3u);
    EXPECT_EQ(w->keys()[1].time, 80.0);
    for (int i = 0; i < 5; ++i) QTest::keyClick(w.get(), Qt::Key_Delete);
    EXPECT_EQ(w->keys().size(), 1u);
}

TEST(CurveEditor, KeysWithANonFiniteTimeOrValueAreLeftOut) {
    SKIP_WITHOUT_DISPLAY();
    CurveEditor w;
    w.setKeys({{0, 0.5f}, {NAN, 1.0f}, {10, INFINITY}, {20, NAN}, {30, 0.25f}});
    ASSERT_EQ(w.keys().size(), 2u);
    EXPECT_EQ(w.keys()[1].time, 30.0);
    EXPECT_EQ(w.track().evaluate(15.0), 0.375f);
}

TEST(CurveEditor, TheEaseHandleSwitchesTheIntervalBetweenSmoothAndLinear) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    w->setSelectedKey(1);  // smooth to key 2; a local maximum, so its smooth tangent is flat
    const auto h = w->handlePoint();
    ASSERT_TRUE(h.has_value());
    const QPointF k = w->keyToWidget(1);
    EXPECT_NEAR(h->y(), k.y(), 0.5);
    Gestures g;
    g.watch(w.get(), &CurveEditor::keysEdited);
    QTest::mousePress(w.get(), Qt::LeftButton, {}, h->toPoint());
    // Towards the next key: linear; back to level: smooth; and towards the next key again.
    const QPointF towardsNext = k + (w->keyToWidget(2) - k) * 0.3;
    dragTo(w.get(), towardsNext);
    EXPECT_EQ(w->keys()[1].interp, Interp::Linear);
    dragTo(w.get(), k + QPointF(60, 0));
    EXPECT_EQ(w->keys()[1].interp, Interp::Smooth);
    dragTo(w.get(), towardsNext);
    QTest::mouseRelease(w.get(), Qt::LeftButton, {}, towardsNext.toPoint());
    EXPECT_EQ(w->keys()[1].interp, Interp::Linear);
    EXPECT_EQ(w->keys()[1].time, 40.0);  // the handle moves no key
    EXPECT_EQ(w->keys()[1].value, 1.0f);
    EXPECT_EQ(g.edits, 3);
    EXPECT_EQ(g.finished, 1);
}

TEST(CurveEditor, WheelZoomsAboutTheCursorMiddleDragPansAndFFits) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    const QPointF at = w->valueToWidget(30, 0.5);
    const QPointF span0 = w->widgetToValue({600, 0}) - w->widgetToValue({100, 200});
    sendWheel(w.get(), at, 240);
    EXPECT_NEAR(w->widgetToValue(at).x(), 30.0, 1e-9);
    const QPointF span1 = w->widgetToValue({600, 0}) - w->widgetToValue({100, 200});
    EXPECT_NEAR(span1.x(), span0.x() / (1.25 * 1.25), 1e-9);
    EXPECT_NEAR(span1.y(), span0.y(), 1e-12);
    sendWheel(w.get(), at, -120, Qt::ControlModifier);
    EXPECT_NEAR(w->widgetToValue(at).y(), 0.5, 1e-9);
    const QPointF span2 = w->widgetToValue({600, 0}) - w->widgetToValue({100, 200});
    EXPECT_NEAR(span2.y(), span0.y() * 1.25, 1e-9);

    const QPointF grabbed = w->widgetToValue({300, 150});
    sendMouse(w.get(), QEvent::MouseButtonPress, {300, 150}, Qt::MiddleButton, Qt::MiddleButton);
    sendMouse(w.get(), QEvent::MouseMove, {340, 130}, Qt::NoButton, Qt::MiddleButton);
    sendMouse(w.get(), QEvent::MouseButtonRelease, {340, 130}, Qt::MiddleButton, Qt::NoButton);
    EXPECT_NEAR(w->widgetToValue({340, 130}).x(), grabbed.x(), 1e-9);
    EXPECT_NEAR(w->widgetToValue({340, 130}).y(), grabbed.y(), 1e-9);

    QTest::keyClick(w.get(), Qt::Key_F);
    for (std::size_t i = 0; i < w->keys().size(); ++i)
        EXPECT_TRUE(w->plotRect().contains(w->keyToWidget(i))) << "key " << i;
    EXPECT_EQ(w->keys().size(), 4u);  // viewing edits nothing
}

TEST(CurveEditor, TheSpinBoxesEditTheSelectedKey) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    auto* frameBox = w->findChild<QDoubleSpinBox*>("keyFrameBox");
    auto* valueBox = w->findChild<QDoubleSpinBox*>("keyValueBox");
    ASSERT_NE(frameBox, nullptr);
    ASSERT_NE(valueBox, nullptr);
    EXPECT_FALSE(frameBox->isEnabled());
    w->setSelectedKey(2);
    EXPECT_EQ(frameBox->value(), 80.0);
    EXPECT_NEAR(valueBox->value(), 0.2, 1e-6);
    Gestures g;
    g.watch(w.get(), &CurveEditor::keysEdited);
    frameBox->setValue(65);
    EXPECT_EQ(w->keys()[2].time, 65.0);
    EXPECT_EQ(w->keys()[2].value, 0.2f);  // the value box's rounding is not written back
    valueBox->setValue(0.35);
    EXPECT_EQ(w->keys()[2].value, 0.35f);
    frameBox->setValue(150);  // past key 3 at 100: clamped, shown where it stayed
    EXPECT_LT(w->keys()[2].time, 100.0);
    EXPECT_EQ(frameBox->value(), std::round(w->keys()[2].time * 100) / 100);
    EXPECT_EQ(g.finished, 3);
}

TEST(CurveEditor, TheDrawnCurveIsFloatTrackEvaluate) {
    SKIP_WITHOUT_DISPLAY();
    auto w = shownCurve();
    w->setCurrentFrame(-50);  // the playhead out of sight
    const QImage img = w->grab().toImage();
    const double dpr = img.devicePixelRatio();
    int checked = 0;
    for (double t : {8.0, 23.0, 47.0, 55.0, 66.0, 73.0, 88.0, 95.0}) {
        const QPointF p = w->valueToWidget(t, w->track().evaluate(t));
        // The column's amber pixels: the curve crosses the column within a pixel of p.
        const int x = int(std::floor(p.x() * dpr));
        double nearest = 1e9;
        for (int y = 0; y < img.height(); ++y) {
            const QColor c = img.pixelColor(x, y);
            if (c.red() > 150 && c.green() > 110 && c.blue() < 110 && c.red() - c.blue() > 80)
                nearest = std::min(nearest, std::abs(y / dpr - p.y()));
        }
        EXPECT_LT(nearest, 2.0) << "frame " << t;
        ++checked;
    }
    EXPECT_EQ(checked, 8);
}

TEST(CurveEditor, Screenshot) {
    SKIP_WITHOUT_DISPLAY();
    auto w = std::make_unique<CurveEditor>();
    w->resize(640, 280);
    w->setFrameRange(0, 120);
    w->setValueRange(0, 1);
    w->setKeys({{0, 0.1f, Interp::Smooth},
                {30, 0.85f, Interp::Smooth},
                {55, 0.4f, Interp::Linear},
                {75, 0.7f, Interp::Step},
                {95, 0.25f, Interp::Smooth},
                {120, 0.6f}});
    w->setCurrentFrame(42);
    w->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(w.get()));
    w->setSelectedKey(1);
    QTest::qWait(50);
    ASSERT_TRUE(w->grab().save(QString::fromStdString((artifactDir() / "widget-curve.png").string())));
}

}  // namespace tl
