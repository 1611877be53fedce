#include "app/editing/bar_graph_editor.h"

#include "app/editing/colours.h"

#include <QContextMenuEvent>
#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QInputDialog>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMenu>
#include <QMessageBox>
#include <QPainter>
#include <QPainterPath>
#include <QSaveFile>
#include <QStandardPaths>
#include <QToolButton>

#include <algorithm>
#include <cmath>

namespace tl::app::editing {

namespace {

using namespace colours;

// The plot's margins: value labels on the left, the hover readout and the presets button above.
constexpr double kMarginLeft = 30.0, kMarginTop = 28.0, kMarginRight = 10.0, kMarginBottom = 10.0;

const QColor kGrid(62, 62, 68);
const QColor kBarHover(236, 192, 100);
const QColor kBarCap(246, 212, 140);
const QColor kBarZero(112, 90, 48);
const QColor kHoverColumn(255, 255, 255, 16);

std::vector<float> sanitize(std::vector<float> values) {
    if (values.empty()) values.assign(1, 0.0f);
    for (float& v : values) v = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f);
    if (static_cast<int>(values.size()) > BarGraphEditor::kMaxBars)
        values = BarGraphEditor::resample(values, BarGraphEditor::kMaxBars);
    return values;
}

}  // namespace

BarGraphEditor::BarGraphEditor(QWidget* parent) : QWidget(parent), m_values(8, 1.0f) {
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setAttribute(Qt::WA_OpaquePaintEvent);

    m_presetsButton = new QToolButton(this);
    m_presetsButton->setObjectName("presetsButton");
    m_presetsButton->setText(tr("Presets") + QString::fromUtf8(" \u25BE"));
    m_presetsButton->setStyleSheet("QToolButton { color: rgb(190, 190, 196); padding: 1px 4px; }"
                                   "QToolButton::menu-indicator { image: none; width: 0; }");
    QFont small = m_presetsButton->font();
    small.setPointSizeF(small.pointSizeF() * 0.9);
    m_presetsButton->setFont(small);
    m_presetsButton->setToolTip(tr("Presets, saved presets, bar count"));
    m_presetsButton->setAutoRaise(true);
    m_presetsButton->setPopupMode(QToolButton::InstantPopup);
    m_presetsButton->setFocusPolicy(Qt::NoFocus);
    auto* menu = new QMenu(m_presetsButton);
    connect(menu, &QMenu::aboutToShow, this, [this, menu] {
        menu->clear();
        fillPresetMenu(menu);
    });
    m_presetsButton->setMenu(menu);

    askPresetName = [this] {
        bool ok = false;
        const QString name = QInputDialog::getText(this, tr("Save preset"), tr("Preset name:"),
                                                   QLineEdit::Normal, QString(), &ok);
        return ok ? name : QString();
    };
    askBarCount = [this](int current) {
        bool ok = false;
        const int n = QInputDialog::getInt(this, tr("Bar count"), tr("Bars:"), current, 1, kMaxBars, 1, &ok);
        return ok ? n : 0;
    };
    showError = [this](const QString& message) { QMessageBox::warning(this, tr("Presets"), message); };
}

void BarGraphEditor::setValues(std::vector<float> values) {
    m_values = sanitize(std::move(values));
    m_dragging = false;
    update();
}

void BarGraphEditor::setBarCount(int n) {
    n = std::clamp(n, 1, kMaxBars);
    if (n == barCount()) return;
    m_values = resample(m_values, n);
    m_dragging = false;
    m_hover = -1;
    update();
}

std::vector<float> BarGraphEditor::resample(const std::vector<float>& values, int n) {
    n = std::clamp(n, 1, kMaxBars);
    const int m = static_cast<int>(values.size());
    if (m == n) return values;
    if (m == 0) return std::vector<float>(n, 0.0f);
    std::vector<float> out(n);
    for (int i = 0; i < n; ++i) {
        // Bar i's centre, as a position among the old bars' centres (0 .. m-1).
        const double p = std::clamp((i + 0.5) / n * m - 0.5, 0.0, double(m - 1));
        const int i0 = static_cast<int>(std::floor(p));
        const int i1 = std::min(i0 + 1, m - 1);
        const double f = p - i0;
        out[i] = static_cast<float>(values[i0] + (values[i1] - values[i0]) * f);
    }
    return out;
}

void BarGraphEditor::setPresetProvider(std::function<std::vector<BarPreset>(int)> provider) {
    m_provider = std::move(provider);
}

void BarGraphEditor::setPresetKind(const QString& kind) {
    m_presetKind = slugify(kind);
    if (m_presetKind.isEmpty()) m_presetKind = QStringLiteral("bars");
}

QString BarGraphEditor::presetFolder() const {
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/presets/" + m_presetKind;
}

QString BarGraphEditor::slugify(const QString& name) {
    // Accented letters keep their base letter ("Fondu enchaîné" → "fondu-enchaine").
    const QString decomposed = name.normalized(QString::NormalizationForm_KD).toLower();
    QString slug;
    for (const QChar c : decomposed) {
        if (c.isMark()) continue;
        const bool keep = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
        if (keep)
            slug += c;
        else if (!slug.endsWith('-'))
            slug += '-';
    }
    while (slug.startsWith('-')) slug.remove(0, 1);
    while (slug.endsWith('-')) slug.chop(1);
    return slug;
}

bool BarGraphEditor::savePreset(const QString& name, QString* error) {
    const QString label = name.trimmed();
    if (label.isEmpty()) {
        if (error) *error = tr("A preset needs a name.");
        return false;
    }
    QString slug = slugify(label);
    if (slug.isEmpty())  // a name with no Latin letter or digit: a stable name from its hash
        slug = "preset-" + QString::fromLatin1(
                               QCryptographicHash::hash(label.toUtf8(), QCryptographicHash::Sha1).toHex().left(10));
    const QString dir = presetFolder();
    const QString path = dir + "/" + slug + ".json";
    if (!QDir().mkpath(dir)) {
        if (error) *error = tr("\"%1\" could not be created.").arg(dir);
        return false;
    }
    QJsonArray values;
    for (float v : m_values) values.append(std::round(double(v) * 1e6) / 1e6);
    const QJsonObject root{{"name", label}, {"values", values}};
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly) || file.write(QJsonDocument(root).toJson()) < 0 || !file.commit()) {
        if (error) *error = tr("\"%1\" could not be written (%2).").arg(path, file.errorString());
        return false;
    }
    return true;
}

std::vector<BarPreset> BarGraphEditor::savedPresets() const {
    std::vector<BarPreset> out;
    const QDir dir(presetFolder());
    for (const QFileInfo& info : dir.entryInfoList({"*.json"}, QDir::Files, QDir::Name)) {
        QFile file(info.filePath());
        if (!file.open(QIODevice::ReadOnly)) continue;
        QJsonParseError parseError;
        const QJsonDocument doc = QJsonDocument::fromJson(file.readAll(), &parseError);
        if (parseError.error != QJsonParseError::NoError || !doc.isObject()) continue;
        const QJsonObject root = doc.object();
        const QString name = root.value("name").toString().trimmed();
        const QJsonArray values = root.value("values").toArray();
        if (name.isEmpty() || values.isEmpty() || values.size() > kMaxBars) continue;
        BarPreset preset{name, tr("Saved preset (%1 values)").arg(values.size()), {}};
        bool ok = true;
        for (const QJsonValue& v : values) {
            if (!v.isDouble() || !std::isfinite(v.toDouble())) {
                ok = false;
                break;
            }
            preset.values.push_back(static_cast<float>(std::clamp(v.toDouble(), 0.0, 1.0)));
        }
        if (ok) out.push_back(std::move(preset));
    }
    return out;
}

void BarGraphEditor::applyPreset(const BarPreset& preset) {
    if (preset.values.empty()) return;
    finishEdit(resample(sanitize(preset.values), barCount()));
}

void BarGraphEditor::fillPresetMenu(QMenu* menu) {
    menu->setToolTipsVisible(true);
    const int n = barCount();
    if (m_provider) {
        for (const BarPreset& p : m_provider(n)) {
            QAction* a = menu->addAction(p.label);
            a->setToolTip(p.description);
            a->setEnabled(!p.values.empty());
            connect(a, &QAction::triggered, this, [this, p] { applyPreset(p); });
        }
    }
    const std::vector<BarPreset> saved = savedPresets();
    if (!saved.empty()) {
        if (!menu->isEmpty()) menu->addSeparator();
        for (const BarPreset& p : saved) {
            QAction* a = menu->addAction(p.label);
            a->setToolTip(p.description);
            connect(a, &QAction::triggered, this, [this, p] { applyPreset(p); });
        }
    }
    if (!menu->isEmpty()) menu->addSeparator();
    connect(menu->addAction(tr("Save as preset…")), &QAction::triggered, this, [this] { askAndSave(); });
    connect(menu->addAction(tr("Bar count…")), &QAction::triggered, this, [this] { askAndSetBarCount(); });
}

void BarGraphEditor::askAndSave() {
    if (!askPresetName) return;
    const QString name = askPresetName();
    if (name.trimmed().isEmpty()) return;  // cancelled (or nothing typed): nothing to save
    QString error;
    if (!savePreset(name, &error) && showError) showError(error);
}

void BarGraphEditor::askAndSetBarCount() {
    if (!askBarCount) return;
    const int n = askBarCount(barCount());
    if (n <= 0) return;
    finishEdit(resample(m_values, n));
}

void BarGraphEditor::finishEdit(std::vector<float> values) {
    if (m_dragging || values == m_values) return;
    m_values = std::move(values);
    m_hover = -1;
    update();
    emit valuesEdited(m_values);
    emit gestureFinished();
}

QRectF BarGraphEditor::plotRect() const {
    return QRectF(kMarginLeft, kMarginTop, std::max(1.0, width() - kMarginLeft - kMarginRight),
                  std::max(1.0, height() - kMarginTop - kMarginBottom));
}

QPointF BarGraphEditor::barPoint(int i, double value) const {
    const QRectF r = plotRect();
    const double w = r.width() / barCount();
    return {r.left() + (i + 0.5) * w, r.bottom() - value * r.height()};
}

int BarGraphEditor::barAt(double x) const {
    const QRectF r = plotRect();
    const int i = static_cast<int>(std::floor((x - r.left()) / r.width() * barCount()));
    return std::clamp(i, 0, barCount() - 1);
}

double BarGraphEditor::valueAt(double y) const {
    const QRectF r = plotRect();
    if (y >= r.bottom() - kSnapPx) return 0.0;
    if (y <= r.top() + kSnapPx) return 1.0;
    return std::clamp((r.bottom() - y) / r.height(), 0.0, 1.0);
}

void BarGraphEditor::paintTo(QPointF pos) {
    const int i0 = barAt(m_last.x()), i1 = barAt(pos.x());
    const double v0 = valueAt(m_last.y()), v1 = valueAt(pos.y());
    bool changed = false;
    auto set = [&](int i, double v) {
        const float f = static_cast<float>(v);
        if (m_values[i] != f) {
            m_values[i] = f;
            changed = true;
        }
    };
    // The bars passed over between the two positions (the one at the last position was set by
    // the previous event), interpolated at their centres.
    const int step = i1 > i0 ? 1 : -1;
    const double dx = pos.x() - m_last.x();
    for (int j = i0 + step; i0 != i1 && j != i1; j += step) {
        const double u = std::clamp((barPoint(j, 0).x() - m_last.x()) / dx, 0.0, 1.0);
        set(j, v0 + (v1 - v0) * u);
    }
    set(i1, v1);
    m_last = pos;
    if (changed) {
        m_changed = true;
        update();
        emit valuesEdited(m_values);
    }
}

void BarGraphEditor::mousePressEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton || m_dragging) {
        QWidget::mousePressEvent(e);
        return;
    }
    setFocus(Qt::MouseFocusReason);
    m_before = m_values;
    m_dragging = true;
    m_changed = false;
    m_last = e->position();
    paintTo(e->position());
}

void BarGraphEditor::mouseMoveEvent(QMouseEvent* e) {
    const int hover = plotRect().adjusted(0, -kSnapPx, 0, kSnapPx).contains(e->position()) || m_dragging
                          ? barAt(e->position().x())
                          : -1;
    if (hover != m_hover) {
        m_hover = hover;
        update();
    }
    if (m_dragging && (e->buttons() & Qt::LeftButton)) paintTo(e->position());
}

void BarGraphEditor::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton || !m_dragging) return;
    if (e->position() != m_last) paintTo(e->position());
    m_dragging = false;
    if (m_changed) emit gestureFinished();
}

void BarGraphEditor::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Escape && m_dragging) {
        m_dragging = false;
        m_values = m_before;
        update();
        emit valuesEdited(m_values);
        emit gestureCancelled();
        return;
    }
    QWidget::keyPressEvent(e);
}

void BarGraphEditor::leaveEvent(QEvent*) {
    if (m_dragging) return;
    m_hover = -1;
    update();
}

void BarGraphEditor::contextMenuEvent(QContextMenuEvent* e) {
    if (m_dragging) return;
    QMenu menu(this);
    fillPresetMenu(&menu);
    menu.exec(e->globalPos());
}

void BarGraphEditor::resizeEvent(QResizeEvent*) {
    m_presetsButton->adjustSize();
    m_presetsButton->move(width() - m_presetsButton->width() - 4, 3);
}

void BarGraphEditor::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), kBackground);
    const QRectF r = plotRect();
    const int n = barCount();
    QFont small = font();
    small.setPointSizeF(small.pointSizeF() * 0.85);

    // The grid at 0, ½ and 1, with its labels.
    p.setFont(small);
    for (double v : {0.0, 0.5, 1.0}) {
        const double y = std::round(r.bottom() - v * r.height()) + 0.5;
        p.setPen(QPen(kGrid, 1, v == 0.5 ? Qt::DashLine : Qt::SolidLine));
        p.drawLine(QPointF(r.left(), y), QPointF(r.right(), y));
        p.setPen(kGridLabel);
        p.drawText(QRectF(0, y - 8, kMarginLeft - 6, 16), Qt::AlignRight | Qt::AlignVCenter,
                   v == 0.5 ? QStringLiteral("0.5") : QString::number(v));
    }

    const double w = r.width() / n;
    if (m_hover >= 0 && m_hover < n) p.fillRect(QRectF(r.left() + m_hover * w, r.top(), w, r.height()), kHoverColumn);

    // The bars: a gap between them while they are wide enough to tell apart, a lighter cap.
    p.setRenderHint(QPainter::Antialiasing);
    const double gap = w >= 6 ? std::min(3.0, w * 0.18) : 0.0;
    const double radius = std::min(2.0, (w - gap) / 4);
    for (int i = 0; i < n; ++i) {
        const double x = r.left() + i * w + gap / 2, bw = w - gap;
        const double h = m_values[i] * r.height();
        if (h < 0.75) {
            p.fillRect(QRectF(x, r.bottom() - 1.5, bw, 1.5), kBarZero);
            continue;
        }
        QPainterPath path;
        path.addRoundedRect(QRectF(x, r.bottom() - h, bw, h + radius), radius, radius);
        p.setClipRect(QRectF(x - 1, r.top() - 2, bw + 2, r.height() + 2));
        p.fillPath(path, i == m_hover ? kBarHover : kValue);
        p.setClipping(false);
        if (bw >= 3) p.fillRect(QRectF(x + radius / 2, r.bottom() - h, bw - radius, std::min(1.5, h)), kBarCap);
    }
    p.setRenderHint(QPainter::Antialiasing, false);
    p.setPen(kFrame);
    p.drawRect(r.adjusted(-0.5, -0.5, 0.5, 0.5));

    // The readout: the hovered bar and its value, else the bar count.
    QFont label = font();
    label.setPointSizeF(label.pointSizeF() * 0.9);
    p.setFont(label);
    const QRectF textRect(kMarginLeft, 2, m_presetsButton->x() - kMarginLeft - 8, kMarginTop - 6);
    if (m_hover >= 0 && m_hover < n) {
        p.setPen(kText);
        p.drawText(textRect, Qt::AlignLeft | Qt::AlignVCenter,
                   tr("bar %1   %2").arg(m_hover).arg(m_values[m_hover], 0, 'f', 3));
    } else {
        p.setPen(kGridLabel);
        p.drawText(textRect, Qt::AlignLeft | Qt::AlignVCenter, n == 1 ? tr("1 bar") : tr("%1 bars").arg(n));
    }
}

}  // namespace tl::app::editing
