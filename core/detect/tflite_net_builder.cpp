#include "detect/tflite_net_builder.h"

#include <map>
#include <stdexcept>

namespace hocap::detect {
namespace {

using cv::dnn::DictValue;
using cv::dnn::LayerParams;

struct Port {
  int layer = -1;
  int output = 0;
  bool nchw = false;  // a 4-D TFLite tensor held as NCHW
};

// TF's SAME padding puts the odd pixel at the end (bottom/right).
std::pair<int, int> samePads(int in, int kernel, int stride, int dilation) {
  const int out = (in + stride - 1) / stride;
  const int total = std::max(0, (out - 1) * stride + (kernel - 1) * dilation + 1 - in);
  return {total / 2, total - total / 2};
}

class Builder {
 public:
  explicit Builder(const TfliteModel& m) : m_(m) {}

  TfliteNet build() {
    if (m_.inputs.size() != 1) throw std::runtime_error("tflite: expected one input");
    TfliteNet out;
    out.inputShape = shape(m_.inputs[0]);
    out.net.setInputsNames({"input"});
    ports_[m_.inputs[0]] = Port{0, 0, shape(m_.inputs[0]).size() == 4};
    net_ = &out.net;
    for (std::size_t i = 0; i < m_.operators.size(); ++i) addOperator(m_.operators[i], static_cast<int>(i));
    for (int t : m_.outputs) {
      const Port p = port(t);
      // A model output must be named by a layer of its own output 0.
      if (p.output != 0) throw std::runtime_error("tflite: model output from a secondary layer output");
      out.outputNames.push_back(names_.at(p.layer));
      out.outputShapes.push_back(shape(t));
    }
    return out;
  }

 private:
  std::vector<int> shape(int t) const { return m_.tensors.at(static_cast<std::size_t>(t)).shape; }

  Port port(int t) const {
    const auto it = ports_.find(t);
    if (it == ports_.end()) throw std::runtime_error("tflite: tensor '" + m_.tensors[static_cast<std::size_t>(t)].name + "' used before it is made");
    return it->second;
  }

  std::vector<float> constant(int t) const {
    const auto it = dequantized_.find(t);
    if (it != dequantized_.end()) return m_.constantFloats(it->second);
    return m_.constantFloats(t);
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
    throw std::runtime_error("tflite: fused activation " + std::to_string(fused) + " not supported");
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
    const auto in = shape(o.inputs[0]), w = shape(o.inputs[1]);
    const auto& opt = o.options;
    // Conv2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 activation, 4 dilation_w, 5 dilation_h.
    // DepthwiseConv2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 depth_multiplier,
    // 4 activation, 5 dilation_w, 6 dilation_h.
    const bool same = opt.integer(0, 1, 0) == 0;
    const int sw = static_cast<int>(opt.integer(1, 4, 1)), sh = static_cast<int>(opt.integer(2, 4, 1));
    const auto fused = opt.integer(depthwise ? 4 : 3, 1, 0);
    const int dw = static_cast<int>(opt.integer(depthwise ? 5 : 4, 4, 1)), dh = static_cast<int>(opt.integer(depthwise ? 6 : 5, 4, 1));
    // Filters: CONV_2D [O, KH, KW, I], DEPTHWISE [1, KH, KW, C]; OpenCV wants [O, I/group, KH, KW].
    const int kh = w[1], kw = w[2];
    const int outC = depthwise ? w[3] : w[0], inC = depthwise ? 1 : w[3];
    const auto wf = constant(o.inputs[1]);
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
      const auto bf = constant(o.inputs[2]);
      lp.blobs.push_back(cv::Mat(1, outC, CV_32F, const_cast<float*>(bf.data())).clone());
    }
    Port src = port(o.inputs[0]);
    int ph = 0, pw = 0;
    if (same) {
      const auto [t, b] = samePads(in[1], kh, sh, dh);
      const auto [l, r] = samePads(in[2], kw, sw, dw);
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
    ports_[o.outputs[0]] = activate(conv, fused);
  }

  void addOperator(const TfliteOperator& o, int index) {
    const auto& opt = o.options;
    LayerParams lp;
    switch (o.builtin) {
      case op::Dequantize:  // float16 weights: read them where they are used
        if (!m_.isConstant(o.inputs[0])) throw std::runtime_error("tflite: DEQUANTIZE of a non-constant");
        dequantized_[o.outputs[0]] = o.inputs[0];
        return;
      case op::Conv2d: return convolution(o, false);
      case op::DepthwiseConv2d: return convolution(o, true);
      case op::Add: {
        if (isConstant(o.inputs[0]) || isConstant(o.inputs[1])) throw std::runtime_error("tflite: ADD of a constant not supported");
        const Port a = port(o.inputs[0]), b = port(o.inputs[1]);
        lp.set("operation", "sum");
        ports_[o.outputs[0]] = activate(Port{add("Eltwise", lp, {a, b}), 0, a.nchw}, opt.integer(0, 1, 0));
        return;
      }
      case op::Prelu: {
        const auto alpha = constant(o.inputs[1]);
        lp.blobs.push_back(cv::Mat(1, static_cast<int>(alpha.size()), CV_32F, const_cast<float*>(alpha.data())).clone());
        const Port a = port(o.inputs[0]);
        ports_[o.outputs[0]] = Port{add("PReLU", lp, {a}), 0, a.nchw};
        return;
      }
      case op::Relu:
      case op::Relu6: {
        const Port a = port(o.inputs[0]);
        ports_[o.outputs[0]] = activate(a, o.builtin == op::Relu ? 1 : 3);
        return;
      }
      case op::Logistic: {
        const Port a = port(o.inputs[0]);
        ports_[o.outputs[0]] = Port{add("Sigmoid", lp, {a}), 0, a.nchw};
        return;
      }
      case op::MaxPool2d: {
        // Pool2DOptions: 0 padding, 1 stride_w, 2 stride_h, 3 filter_width, 4 filter_height, 5 activation.
        const auto in = shape(o.inputs[0]);
        const int sw = static_cast<int>(opt.integer(1, 4, 1)), sh = static_cast<int>(opt.integer(2, 4, 1));
        const int fw = static_cast<int>(opt.integer(3, 4, 1)), fh = static_cast<int>(opt.integer(4, 4, 1));
        Port src = port(o.inputs[0]);
        int ph = 0, pw = 0;
        if (opt.integer(0, 1, 0) == 0) {
          const auto [t, b] = samePads(in[1], fh, sh, 1);
          const auto [l, r] = samePads(in[2], fw, sw, 1);
          // Zero padding would be wrong for a max over negative values: only the symmetric case.
          if (t != b || l != r) throw std::runtime_error("tflite: MAX_POOL_2D with asymmetric SAME padding");
          ph = t, pw = l;
        }
        lp.set("pool", "max");
        lp.set("kernel_h", fh);
        lp.set("kernel_w", fw);
        lp.set("stride_h", sh);
        lp.set("stride_w", sw);
        lp.set("pad_h", ph);
        lp.set("pad_w", pw);
        ports_[o.outputs[0]] = activate(Port{add("Pooling", lp, {src}), 0, true}, opt.integer(5, 1, 0));
        return;
      }
      case op::Mean: {
        // Only the global average over H and W (the landmark model's last pooling).
        const auto axes = m_.constantInts(o.inputs[1]);
        if (axes != std::vector<std::int32_t>{1, 2}) throw std::runtime_error("tflite: MEAN over other axes than H,W");
        lp.set("pool", "ave");
        lp.set("global_pooling", true);
        ports_[o.outputs[0]] = Port{add("Pooling", lp, {port(o.inputs[0])}), 0, false};
        return;
      }
      case op::FullyConnected: {
        // Weights [O, I] as OpenCV's InnerProduct; the input is flattened from axis 1.
        Port src = port(o.inputs[0]);
        const auto in = shape(o.inputs[0]);
        if (src.nchw && in.size() == 4 && in[1] * in[2] > 1) src = toNhwc(src);
        const auto w = shape(o.inputs[1]);
        const auto wf = constant(o.inputs[1]);
        lp.blobs.push_back(cv::Mat(w[0], w[1], CV_32F, const_cast<float*>(wf.data())).clone());
        const bool bias = o.inputs.size() > 2 && o.inputs[2] >= 0;
        if (bias) {
          const auto bf = constant(o.inputs[2]);
          lp.blobs.push_back(cv::Mat(1, w[0], CV_32F, const_cast<float*>(bf.data())).clone());
        }
        lp.set("num_output", w[0]);
        lp.set("bias_term", bias);
        lp.set("axis", 1);
        ports_[o.outputs[0]] = activate(Port{add("InnerProduct", lp, {src}), 0, false}, opt.integer(0, 1, 0));
        return;
      }
      case op::Pad: {
        // The palm model pads channels with zeros before a residual add; pads are NHWC pairs.
        const auto pads = m_.constantInts(o.inputs[1]);
        if (pads.size() != 8) throw std::runtime_error("tflite: PAD of a non-4-D tensor");
        const int nchw[8] = {pads[0], pads[1], pads[6], pads[7], pads[2], pads[3], pads[4], pads[5]};
        lp.set("paddings", DictValue::arrayInt(nchw, 8));
        lp.set("value", 0.f);
        ports_[o.outputs[0]] = Port{add("Padding", lp, {port(o.inputs[0])}), 0, true};
        return;
      }
      case op::ResizeBilinear: {
        // ResizeBilinearOptions: 2 align_corners, 3 half_pixel_centers (TF's default: neither).
        const auto out = shape(o.outputs[0]);
        lp.set("interpolation", "bilinear");
        lp.set("height", out[1]);
        lp.set("width", out[2]);
        lp.set("align_corners", opt.integer(2, 1, 0) != 0);
        lp.set("half_pixel_centers", opt.integer(3, 1, 0) != 0);
        ports_[o.outputs[0]] = Port{add("Resize", lp, {port(o.inputs[0])}), 0, true};
        return;
      }
      case op::Reshape: {
        Port src = port(o.inputs[0]);
        if (src.nchw) src = toNhwc(src);  // TFLite flattens in NHWC order
        const auto out = shape(o.outputs[0]);
        lp.set("dim", DictValue::arrayInt(out.data(), static_cast<int>(out.size())));
        ports_[o.outputs[0]] = Port{add("Reshape", lp, {src}), 0, false};
        return;
      }
      case op::Concatenation: {
        std::vector<Port> in;
        for (int t : o.inputs) in.push_back(port(t));
        // ConcatenationOptions: 0 axis, 1 activation.
        int axis = static_cast<int>(opt.integer(0, 4, 0));
        const int rank = static_cast<int>(shape(o.outputs[0]).size());
        if (axis < 0) axis += rank;
        if (in[0].nchw) axis = std::vector<int>{0, 2, 3, 1}[static_cast<std::size_t>(axis)];
        lp.set("axis", axis);
        ports_[o.outputs[0]] = activate(Port{add("Concat", lp, in), 0, in[0].nchw}, opt.integer(1, 1, 0));
        return;
      }
      default:
        throw std::runtime_error("tflite: operator " + std::to_string(o.builtin) + " (#" + std::to_string(index) + ") not supported");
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
};

}  // namespace

TfliteNet buildTfliteNet(const TfliteModel& model) { return Builder(model).build(); }

}  // namespace hocap::detect
