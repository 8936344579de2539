#include "detect/tflite_net_builder.h"

#include <limits>
#include <map>
#include <stdexcept>

#include "io/format_error.h"

namespace hocap::detect {
namespace {

using cv::dnn::DictValue;
using cv::dnn::LayerParams;

struct Port {
  int layer = -1;
  int output = 0;
  bool nchw = false;  // a 4-D TFLite tensor held as NCHW
};

// Bounds on what a model may ask of OpenCV: far beyond the hand models (224 px, 1152
// channels, 7x7 kernels), far inside int arithmetic.
constexpr int kMaxDim = 1 << 16;       // any dimension of a tensor
constexpr int kMaxKernelStep = 1024;   // strides and dilations
// The constants the builder copies out (and OpenCV copies again), per byte of the model: the
// hand models use each constant once, so this is only reached by a model naming one constant
// from many operators.
constexpr std::size_t kCopiesPerModelByte = 4;

// TF's SAME padding puts the odd pixel at the end (bottom/right). Arguments are bounded by
// the checks below (in, kernel <= 2^16, stride, dilation <= 2^10): no int overflow.
std::pair<int, int> samePads(int in, int kernel, int stride, int dilation) {
  const int out = (in + stride - 1) / stride;
  const int total = std::max(0, (out - 1) * stride + (kernel - 1) * dilation + 1 - in);
  return {total / 2, total - total / 2};
}

class Builder {
 public:
  explicit Builder(const TfliteModel& m) : m_(m) {}

  TfliteNet build() {
    if (m_.inputs.size() != 1) fail("expected one input, the model has " + std::to_string(m_.inputs.size()));
    TfliteNet out;
    out.file = m_.file();
    out.inputShape = shape(m_.inputs[0]);
    out.net.setInputsNames({"input"});
    ports_[m_.inputs[0]] = Port{0, 0, shape(m_.inputs[0]).size() == 4};
    net_ = &out.net;
    for (std::size_t i = 0; i < m_.operators.size(); ++i) {
      where_ = "operator #" + std::to_string(i) + " (" + std::to_string(m_.operators[i].builtin) + "): ";
      addOperator(m_.operators[i], static_cast<int>(i));
    }
    where_.clear();
    for (int t : m_.outputs) {
      const Port p = port(t);
      // A model output must be named by a layer of its own output 0.
      if (p.output != 0) fail("model output from a secondary layer output");
      const auto name = names_.find(p.layer);
      if (name == names_.end()) fail("model output " + std::to_string(t) + " is the model's input");
      out.outputNames.push_back(name->second);
      out.outputShapes.push_back(shape(t));
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw io::FormatError(m_.file(), "TFLite model: " + where_ + what); }

  // Tensor indices were checked when the model was read; -1 (an omitted input) is not a tensor.
  const TfliteTensor& tensor(int t) const {
    if (t < 0 || t >= static_cast<int>(m_.tensors.size())) fail("tensor " + std::to_string(t) + " is missing");
    return m_.tensors[static_cast<std::size_t>(t)];
  }
  std::vector<int> shape(int t) const { return tensor(t).shape; }

  // A shape of exactly `rank` dimensions, each in [1, kMaxDim].
  std::vector<int> shape(int t, std::size_t rank) const {
    auto s = shape(t);
    if (s.size() != rank) fail("tensor '" + tensor(t).name + "' has " + std::to_string(s.size()) + " dimensions, expected " + std::to_string(rank));
    for (int d : s)
      if (d < 1 || d > kMaxDim) fail("tensor '" + tensor(t).name + "' has a dimension of " + std::to_string(d));
    return s;
  }

  // The tensor of an operator's input or output `k`, which must be there.
  int in(const TfliteOperator& o, std::size_t k) const {
    if (k >= o.inputs.size() || o.inputs[k] < 0) fail("input " + std::to_string(k) + " is missing");
    return o.inputs[k];
  }
  int out(const TfliteOperator& o, std::size_t k = 0) const {
    if (k >= o.outputs.size() || o.outputs[k] < 0) fail("output " + std::to_string(k) + " is missing");
    return o.outputs[k];
  }

  // An integer option in [lo, hi].
  int option(const FlatTable& opt, int field, int fallback, int lo, int hi, const char* name) const {
    const auto v = opt.integer(field, 4, fallback);
    if (v < lo || v > hi) fail(std::string(name) + " " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }

  Port port(int t) const {
    const auto it = ports_.find(t);
    if (it == ports_.end()) fail("tensor '" + tensor(t).name + "' used before it is made");
    return it->second;
  }

  std::vector<float> constant(int t) {
    const auto it = dequantized_.find(t);
    const int source = it != dequantized_.end() ? it->second : t;
    // Each copy is charged before it is made: constants shared by many operators would
    // otherwise multiply a small file into any amount of memory.
    const std::size_t bytes = 2 * m_.constantBytes(source);  // float16 doubles in size
    if (bytes > copyBudget_) fail("its operators copy out more constant data than " + std::to_string(kCopiesPerModelByte) + " times the model's size");
    copyBudget_ -= bytes;
    return m_.constantFloats(source);
  }

  // `n` elements of a constant, exactly: a shorter one would be read past its end by OpenCV.
  std::vector<float> constant(int t, std::int64_t n, const char* what) {
    auto values = constant(t);
    if (static_cast<std::int64_t>(values.size()) != n)
      fail(std::string(what) + " has " + std::to_string(values.size()) + " values, its shape needs " + std::to_string(n));
    return values;
  }

  // Elements of a shape of checked dimensions (each <= 2^16): refused past 2^40, so that
  // the next factor cannot overflow.
  std::int64_t product(const std::vector<int>& dims) const {
    std::int64_t p = 1;
    for (int d : dims) {
      p *= d;
      if (p > (std::int64_t{1} << 40)) fail("a tensor of more than 2^40 elements");
    }
    return p;
  }
  bool isConstant(int t) const { return dequantized_.count(t) || m_.isConstant(t); }

  int add(const std::string& type, LayerParams& lp, const std::vector<Port>& inputs) {
    const std::string name = type + "_" + std::to_string(counter_++);
    lp.name = name;
    lp.type = type;
    const int id = net_->addLayer(name, type, lp);
    names_[id] = name;
    for (std::size_t i = 0; i < inputs.size(); ++i) net_->connect(inputs[i].layer, inputs[i].output, id, static_cast<int>(i));
    return id;
  }

  // fused_activation_function: 0 none, 1 RELU, 3 RELU6.
  Port activate(Port p, std::int64_t fused) {
    if (fused == 0) return p;
    LayerParams lp;
    if (fused == 1) return Port{add("ReLU", lp, {p}), 0, p.nchw};
    if (fused == 3) {
      lp.set("min_value", 0.f);
      lp.set("max_value", 6.f);
      return Port{add("ReLU6", lp, {p}), 0, p.nchw};
    }
    fail("fused activation " + std::to_string(fused) + " not supported");
  }

  // Explicit padding as its own layer when TF's SAME padding is asymmetric.
  Port padSpatial(Port p, int top, int bottom, int left, int right) {
    LayerParams lp;
    const int pads[8] = {0, 0, 0, 0, top, bottom, left, right};
    lp.set("paddings", DictValue::arrayInt(pads, 8));
    lp.set("value", 0.f);
    return Port{add("Padding", lp, {p}), 0, true};
  }

  void convolution(const TfliteOperator& o, bool depthwise) {
    const auto inShape = shape(in(o, 0), 4), w = shape(in(o, 1), 4);
    const auto& opt = o.options;
    // Conv2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 activation, 4 dilation_w, 5 dilation_h.
    // DepthwiseConv2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 depth_multiplier,
    // 4 activation, 5 dilation_w, 6 dilation_h.
    const bool same = opt.integer(0, 1, 0) == 0;
    const int sw = option(opt, 1, 1, 1, kMaxKernelStep, "stride_w"), sh = option(opt, 2, 1, 1, kMaxKernelStep, "stride_h");
    const auto fused = opt.integer(depthwise ? 4 : 3, 1, 0);
    const int dw = option(opt, depthwise ? 5 : 4, 1, 1, kMaxKernelStep, "dilation_w");
    const int dh = option(opt, depthwise ? 6 : 5, 1, 1, kMaxKernelStep, "dilation_h");
    // Filters: CONV_2D [O, KH, KW, I], DEPTHWISE [1, KH, KW, C]; OpenCV wants [O, I/group, KH, KW].
    const int kh = w[1], kw = w[2];
    const int outC = depthwise ? w[3] : w[0], inC = depthwise ? 1 : w[3];
    const auto wf = constant(in(o, 1), product(w), "the filter");
    cv::Mat weights(std::vector<int>{outC, inC, kh, kw}, CV_32F);
    float* dst = weights.ptr<float>();
    for (int oc = 0; oc < outC; ++oc)
      for (int ic = 0; ic < inC; ++ic)
        for (int y = 0; y < kh; ++y)
          for (int x = 0; x < kw; ++x) {
            const std::size_t src = depthwise ? static_cast<std::size_t>((y * kw + x) * outC + oc)
                                              : static_cast<std::size_t>(((oc * kh + y) * kw + x) * inC + ic);
            dst[((oc * inC + ic) * kh + y) * kw + x] = wf.at(src);
          }
    LayerParams lp;
    lp.blobs.push_back(weights);
    const bool bias = o.inputs.size() > 2 && o.inputs[2] >= 0;
    if (bias) {
      const auto bf = constant(o.inputs[2], outC, "the bias");
      lp.blobs.push_back(cv::Mat(1, outC, CV_32F, const_cast<float*>(bf.data())).clone());
    }
    Port src = port(in(o, 0));
    int ph = 0, pw = 0;
    if (same) {
      const auto [t, b] = samePads(inShape[1], kh, sh, dh);
      const auto [l, r] = samePads(inShape[2], kw, sw, dw);
      if (t == b && l == r) ph = t, pw = l;
      else src = padSpatial(src, t, b, l, r);
    }
    lp.set("kernel_h", kh);
    lp.set("kernel_w", kw);
    lp.set("stride_h", sh);
    lp.set("stride_w", sw);
    lp.set("dilation_h", dh);
    lp.set("dilation_w", dw);
    lp.set("pad_h", ph);
    lp.set("pad_w", pw);
    lp.set("num_output", outC);
    lp.set("group", depthwise ? outC : 1);
    lp.set("bias_term", bias);
    const Port conv{add("Convolution", lp, {src}), 0, true};
    ports_[out(o)] = activate(conv, fused);
  }

  void addOperator(const TfliteOperator& o, int index) {
    const auto& opt = o.options;
    LayerParams lp;
    switch (o.builtin) {
      case op::Dequantize:  // float16 weights: read them where they are used
        if (!m_.isConstant(in(o, 0))) fail("DEQUANTIZE of a non-constant");
        dequantized_[out(o)] = in(o, 0);
        return;
      case op::Conv2d: return convolution(o, false);
      case op::DepthwiseConv2d: return convolution(o, true);
      case op::Add: {
        if (isConstant(in(o, 0)) || isConstant(in(o, 1))) fail("ADD of a constant not supported");
        const Port a = port(in(o, 0)), b = port(in(o, 1));
        lp.set("operation", "sum");
        ports_[out(o)] = activate(Port{add("Eltwise", lp, {a, b}), 0, a.nchw}, opt.integer(0, 1, 0));
        return;
      }
      case op::Prelu: {
        const auto alpha = constant(in(o, 1));
        if (alpha.empty() || alpha.size() > static_cast<std::size_t>(kMaxDim)) fail("PRELU with " + std::to_string(alpha.size()) + " slopes");
        lp.blobs.push_back(cv::Mat(1, static_cast<int>(alpha.size()), CV_32F, const_cast<float*>(alpha.data())).clone());
        const Port a = port(in(o, 0));
        ports_[out(o)] = Port{add("PReLU", lp, {a}), 0, a.nchw};
        return;
      }
      case op::Relu:
      case op::Relu6: {
        const Port a = port(in(o, 0));
        ports_[out(o)] = activate(a, o.builtin == op::Relu ? 1 : 3);
        return;
      }
      case op::Logistic: {
        const Port a = port(in(o, 0));
        ports_[out(o)] = Port{add("Sigmoid", lp, {a}), 0, a.nchw};
        return;
      }
      case op::MaxPool2d: {
        // Pool2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 filter_width, 4 filter_height, 5 activation.
        const auto inShape = shape(in(o, 0), 4);
        const int sw = option(opt, 1, 1, 1, kMaxKernelStep, "stride_w"), sh = option(opt, 2, 1, 1, kMaxKernelStep, "stride_h");
        const int fw = option(opt, 3, 1, 1, kMaxDim, "filter_width"), fh = option(opt, 4, 1, 1, kMaxDim, "filter_height");
        Port src = port(in(o, 0));
        int ph = 0, pw = 0;
        if (opt.integer(0, 1, 0) == 0) {
          const auto [t, b] = samePads(inShape[1], fh, sh, 1);
          const auto [l, r] = samePads(inShape[2], fw, sw, 1);
          // Zero padding would be wrong for a max over negative values: only the symmetric case.
          if (t != b || l != r) fail("MAX_POOL_2D with asymmetric SAME padding");
          ph = t, pw = l;
        }
        lp.set("pool", "max");
        lp.set("kernel_h", fh);
        lp.set("kernel_w", fw);
        lp.set("stride_h", sh);
        lp.set("stride_w", sw);
        lp.set("pad_h", ph);
        lp.set("pad_w", pw);
        ports_[out(o)] = activate(Port{add("Pooling", lp, {src}), 0, true}, opt.integer(5, 1, 0));
        return;
      }
      case op::Mean: {
        // Only the global average over H and W (the landmark model's last pooling).
        const auto axes = m_.constantInts(in(o, 1));
        if (axes != std::vector<std::int32_t>{1, 2}) fail("MEAN over other axes than H,W");
        lp.set("pool", "ave");
        lp.set("global_pooling", true);
        ports_[out(o)] = Port{add("Pooling", lp, {port(in(o, 0))}), 0, false};
        return;
      }
      case op::FullyConnected: {
        // Weights [O, I] as OpenCV's InnerProduct; the input is flattened from axis 1.
        Port src = port(in(o, 0));
        const auto inShape = shape(in(o, 0));
        if (src.nchw && inShape.size() == 4 && static_cast<std::int64_t>(inShape[1]) * inShape[2] > 1) src = toNhwc(src);
        const auto w = shape(in(o, 1), 2);
        const auto wf = constant(in(o, 1), product(w), "the weights");
        lp.blobs.push_back(cv::Mat(w[0], w[1], CV_32F, const_cast<float*>(wf.data())).clone());
        const bool bias = o.inputs.size() > 2 && o.inputs[2] >= 0;
        if (bias) {
          const auto bf = constant(o.inputs[2], w[0], "the bias");
          lp.blobs.push_back(cv::Mat(1, w[0], CV_32F, const_cast<float*>(bf.data())).clone());
        }
        lp.set("num_output", w[0]);
        lp.set("bias_term", bias);
        lp.set("axis", 1);
        ports_[out(o)] = activate(Port{add("InnerProduct", lp, {src}), 0, false}, opt.integer(0, 1, 0));
        return;
      }
      case op::Pad: {
        // The palm model pads channels with zeros before a residual add; pads are NHWC pairs.
        const auto pads = m_.constantInts(in(o, 1));
        if (pads.size() != 8) fail("PAD of a non-4-D tensor");
        for (auto p : pads)
          if (p < 0 || p > kMaxDim) fail("PAD by " + std::to_string(p));
        const int nchw[8] = {pads[0], pads[1], pads[6], pads[7], pads[2], pads[3], pads[4], pads[5]};
        lp.set("paddings", DictValue::arrayInt(nchw, 8));
        lp.set("value", 0.f);
        ports_[out(o)] = Port{add("Padding", lp, {port(in(o, 0))}), 0, true};
        return;
      }
      case op::ResizeBilinear: {
        // ResizeBilinearOptions: 2 align_corners, 3 half_pixel_centers (TF's default: neither).
        const auto outShape = shape(out(o), 4);
        lp.set("interpolation", "bilinear");
        lp.set("height", outShape[1]);
        lp.set("width", outShape[2]);
        lp.set("align_corners", opt.integer(2, 1, 0) != 0);
        lp.set("half_pixel_centers", opt.integer(3, 1, 0) != 0);
        ports_[out(o)] = Port{add("Resize", lp, {port(in(o, 0))}), 0, true};
        return;
      }
      case op::Reshape: {
        Port src = port(in(o, 0));
        if (src.nchw) src = toNhwc(src);  // TFLite flattens in NHWC order
        const auto outShape = shape(out(o));
        for (int d : outShape)
          if (d < -1 || d > kMaxDim) fail("RESHAPE to a dimension of " + std::to_string(d));
        lp.set("dim", DictValue::arrayInt(outShape.data(), static_cast<int>(outShape.size())));
        ports_[out(o)] = Port{add("Reshape", lp, {src}), 0, false};
        return;
      }
      case op::Concatenation: {
        if (o.inputs.empty()) fail("CONCATENATION of nothing");
        std::vector<Port> inputs;
        for (std::size_t k = 0; k < o.inputs.size(); ++k) inputs.push_back(port(in(o, k)));
        // ConcatenationOptions: 0 axis, 1 activation.
        const int rank = static_cast<int>(shape(out(o)).size());
        int axis = option(opt, 0, 0, -rank, rank - 1, "axis");
        if (axis < 0) axis += rank;
        if (inputs[0].nchw) {
          if (rank != 4) fail("CONCATENATION of NCHW tensors into " + std::to_string(rank) + " dimensions");
          axis = std::vector<int>{0, 2, 3, 1}[static_cast<std::size_t>(axis)];
        }
        lp.set("axis", axis);
        ports_[out(o)] = activate(Port{add("Concat", lp, inputs), 0, inputs[0].nchw}, opt.integer(1, 1, 0));
        return;
      }
      default:
        fail("operator " + std::to_string(o.builtin) + " (#" + std::to_string(index) + ") not supported");
    }
  }

  Port toNhwc(Port p) {
    LayerParams lp;
    const int order[4] = {0, 2, 3, 1};
    lp.set("order", DictValue::arrayInt(order, 4));
    return Port{add("Permute", lp, {p}), 0, false};
  }

  const TfliteModel& m_;
  cv::dnn::Net* net_ = nullptr;
  std::map<int, Port> ports_;
  std::map<int, std::string> names_;  // layer id -> name
  std::map<int, int> dequantized_;  // DEQUANTIZE output -> its float16 constant
  int counter_ = 0;
  std::string where_;  // the operator being built, for errors
  std::size_t copyBudget_ = kCopiesPerModelByte * m_.sizeInBytes();
};

}  // namespace

TfliteNet buildTfliteNet(const TfliteModel& model) {
  // OpenCV checks the layers as they are added: what it refuses is the model's fault too.
  try {
    return Builder(model).build();
  } catch (const cv::Exception& e) {
    throw io::FormatError(model.file(), "TFLite model: OpenCV cannot build it (" + e.err + ")");
  }
}

}  // namespace hocap::detect
